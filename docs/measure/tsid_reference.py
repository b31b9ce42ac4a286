"""The C++ reference's control step (TSID + eiquadprog) beside ours, on this machine.

Usage (repository root, the project's venv, PYTHONPATH=.):

    python docs/measure/tsid_reference.py TSID_PYTHON [N]

``TSID_PYTHON``: a Python with ``tsid`` from PyPI (not a project dependency; e.g.
``python -m venv /tmp/tsid && /tmp/tsid/bin/pip install --only-binary :all: tsid==1.7.1
pin==3.4.0 'cmeel-urdfdom<5' 'cmeel-tinyxml2<11'``: tsid 1.7.1's wheel is built against
pin 3.4.0). The same N states as ``pushrec bench wbc`` (the standing VH, seeded joint
offsets and velocities, both soles in contact) are solved by

* ours: :class:`~pushrec_cosim.wbc.controller.WholeBodyController` (the bench's loop);
* TSID's ``InverseDynamicsFormulationAccForce`` with ``SolverHQuadProgFast`` (eiquadprog)
  on the same URDF: two ``Contact6d`` (the sole rectangles' corners, friction
  ``FRICTION_FRACTION * mu``, a minimum normal force), a COM task and a posture task,
  actuation bounds (the URDF's efforts) and joint velocity bounds; the time of
  ``computeProblemData`` (its dynamics and matrices) plus ``solve``.

Both run in turn in two processes of this one invocation (ours first). Prints one JSON
object: medians and p90 in ms, the TSID problem's sizes.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time

WORKER = r'''
import json, sys, time
import numpy as np
import pinocchio as pin
import tsid.tsid_pywrap as tsid

spec = json.load(open(sys.argv[1]))
robot = tsid.RobotWrapper(spec["urdf"], [], pin.JointModelFreeFlyer(), False)
model = robot.model()
form = tsid.InverseDynamicsFormulationAccForce("tsid", robot, False)
q0, v0 = np.array(spec["states"][0][0]), np.array(spec["states"][0][1])
form.computeProblemData(0.0, q0, v0)
data = form.data()
corners = np.array(spec["corners"]).T  # (3, 4) in the sole frame
keep = []  # TSID keeps references to its contacts and tasks, not the objects: hold them
for frame in spec["soles"]:
    c = tsid.Contact6d("contact_" + frame, robot, frame, corners, np.array([0.0, 0.0, 1.0]),
                       spec["mu"], spec["f_min"], 2000.0)
    c.setKp(30.0 * np.ones(6))
    c.setKd(2.0 * np.sqrt(30.0) * np.ones(6))
    c.setReference(robot.framePosition(data, model.getFrameId(frame)))
    form.addRigidContact(c, 1e-5)
    keep.append(c)
com = tsid.TaskComEquality("com", robot)
com.setKp(20.0 * np.ones(3))
com.setKd(2.0 * np.sqrt(20.0) * np.ones(3))
com.setReference(tsid.TrajectoryEuclidianConstant("com", robot.com(data)).computeNext())
form.addMotionTask(com, 1.0, 1, 0.0)
posture = tsid.TaskJointPosture("posture", robot)
posture.setKp(10.0 * np.ones(robot.na))
posture.setKd(2.0 * np.sqrt(10.0) * np.ones(robot.na))
posture.setReference(tsid.TrajectoryEuclidianConstant("posture", q0[7:]).computeNext())
form.addMotionTask(posture, 1e-3, 1, 0.0)
act = tsid.TaskActuationBounds("actuation", robot)
tau = np.array(spec["tau_max"])
act.setBounds(-tau, tau)
form.addActuationTask(act, 1.0, 0, 0.0)
jb = tsid.TaskJointBounds("joint_bounds", robot, spec["dt"])
vmax = spec["v_max"] * np.ones(robot.na)
jb.setVelocityBounds(-vmax, vmax)
form.addMotionTask(jb, 1.0, 0, 0.0)
solver = tsid.SolverHQuadProgFast("eiquadprog")
solver.resize(form.nVar, form.nEq, form.nIn)
total, build, solve, failed = [], [], [], 0
for i, (q, v) in enumerate(spec["states"]):
    q, v = np.array(q), np.array(v)
    t0 = time.perf_counter()
    hqp = form.computeProblemData(0.0, q, v)
    t1 = time.perf_counter()
    sol = solver.solve(hqp)
    t2 = time.perf_counter()
    failed += sol.status != 0
    if i >= 5:
        total.append(t2 - t0); build.append(t1 - t0); solve.append(t2 - t1)
print(json.dumps({"total": total, "build": build, "solve": solve, "failed": failed,
                  "n_var": form.nVar, "n_eq": form.nEq, "n_in": form.nIn}))
'''


def _ms(x: list[float]) -> dict[str, float]:
    import numpy as np

    a = 1e3 * np.asarray(x)
    return {"median_ms": float(np.median(a)), "p90_ms": float(np.percentile(a, 90))}


def main(tsid_python: str, n: int = 200, seed: int = 0) -> dict:
    """Ours and TSID's control step on the same ``n`` states (see the module docstring)."""
    import numpy as np

    from pushrec_cosim.bench.wbc import _model, bench_states
    from pushrec_cosim.config import defaults as D
    from pushrec_cosim.config.constants import PAPER_MU
    from pushrec_cosim.model.body_geometry import sole_rectangle_local
    from pushrec_cosim.model.vh import build_vh, urdf_path
    from pushrec_cosim.wbc.controller import ControllerParams, WholeBodyController

    model, frames, q0, _ = _model()
    states = bench_states(model.nv, q0, n + 5, seed)
    ctrl = WholeBodyController(model, frames, ControllerParams())
    contacts = dict.fromkeys(frames, True)
    ours = []
    for i, (q, v) in enumerate(states):
        t0 = time.perf_counter()
        ctrl.step(0.0, q, v, contacts)
        if i >= 5:
            ours.append(time.perf_counter() - t0)
    corners = [[x, y, 0.0] for x, y in sole_rectangle_local()]
    spec = {"urdf": str(urdf_path(build_vh())), "soles": list(frames.values()),
            "corners": corners, "mu": D.FRICTION_FRACTION * PAPER_MU,
            "f_min": D.MIN_NORMAL_FORCE_N / 4.0, "tau_max": model.effortLimit[6:].tolist(),
            "v_max": D.JOINT_SPEED_MAX_RAD_S, "dt": D.CONTROLLER_PERIOD_S,
            "states": [(q.tolist(), v.tolist()) for q, v in states]}
    with tempfile.NamedTemporaryFile("w", suffix=".json") as f:
        json.dump(spec, f)
        f.flush()
        out = subprocess.run([tsid_python, "-c", WORKER, f.name], capture_output=True,
                             text=True, check=True)
    t = json.loads(out.stdout.strip().splitlines()[-1])
    return {"n": n, "ours_step": _ms(ours), "tsid_step": _ms(t["total"]),
            "tsid_compute_problem_data": _ms(t["build"]), "tsid_solve": _ms(t["solve"]),
            "tsid_failed_solves": t["failed"],
            "tsid_sizes": {"variables": t["n_var"], "equalities": t["n_eq"],
                           "inequalities": t["n_in"]},
            "ratio_ours_over_tsid": float(np.median(ours) / np.median(t["total"]))}


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1], *(int(a) for a in sys.argv[2:])), indent=1))
