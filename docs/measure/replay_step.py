# ruff: noqa  (a measurement script for docs/)
"""docs/robustness.md: replay one control step of a stored run with variants of the controller.

The whole-body QP is solved again on the logged state (q, v, soles in contact) at the step
nearest T, once with the run's own controller settings and once per variant (any
ControllerParams field, e.g. w_v=10.0 or min_normal_force_N=0.0), and the COM acceleration
it would command, the kinetic energies after the energy horizon and each sole's normal force
are printed. No swing command is replayed: use it on double-support instants.

Run: PYTHONPATH=. python docs/measure/replay_step.py RESULTS_DIR KEY T [VARIANT ...]
     (KEY: a run's key, see `pushrec study status DIR --json`; VARIANT: name=value)
"""
import dataclasses, sys
import numpy as np
from pushrec_cosim.report.data import read_results
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.model.pinocchio_model import load_pinocchio
from pushrec_cosim.config.constants import GRAVITY_MPS2
from pushrec_cosim.wbc.controller import ControllerParams, WholeBodyController
from pushrec_cosim.recovery import columns as col

root, key, t_s = sys.argv[1], sys.argv[2], float(sys.argv[3])
res = read_results(root)
run = res.resolved_run(key)
if run is None:
    sys.exit(f"{root}: run {key} is not a run of its study.toml on this tree (results of other "
             "code: run the study again)")
frame = res.timeseries(key)
vh = build_vh(); model, _ = load_pinocchio(vh)
T = col.name("t", "s")
k = int(np.argmin(np.abs(frame[T].to_numpy() - t_s)))
q = frame[col.q_names(vh.joint_names)].iloc[k].to_numpy()
v = frame[col.v_names(vh.joint_names)].iloc[k].to_numpy()
contact = {lb: bool(frame[col.contact(lb)].iloc[k] > 0.5) for lb in vh.sole_frames}
base = ControllerParams.from_run(run)
print(f"t = {frame[T].iloc[k]:.3f} s, soles in contact: {contact}")
for arg in ["default", *sys.argv[4:]]:
    kw = {} if arg == "default" else {arg.split("=")[0]: type(getattr(base, arg.split("=")[0]))(
        float(arg.split("=")[1]))}
    params = dataclasses.replace(base, **kw)
    ctrl = WholeBodyController(model, vh.sole_frames, params,
                               params.joint_limits(vh.lower_rad, vh.upper_rad, vh.effort_Nm))
    out = ctrl.step(float(frame[T].iloc[k]), q, v, contact)
    force = sum(w[:3] for w in out.result.wrenches.values())
    a_com = force / out.terms.mass_kg - np.array([0.0, 0.0, GRAVITY_MPS2])
    print(f"{arg:28s} a_com {np.round(a_com, 2)} m/s^2 (v_com {np.round(out.terms.com_velocity_world, 3)})"
          f"  E_KCOM {out.result.e_kcom:6.2f} J  E_KINT {out.result.e_kint:6.2f} J"
          f"  f_n {[round(float(w[2])) for w in out.result.wrenches.values()]} N"
          f"{'  (relaxed)' if out.relaxed else ''}")
