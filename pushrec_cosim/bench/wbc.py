"""Benchmark of one whole-body control step (dynamics + QP build + solve) on the VH.

``run(repeats)`` returns one figure per installed QP solver:
``{"name": "wbc_step_<solver>", "median_s", "p90_s", "n", "dynamics_median_s",
"build_median_s", "solve_median_s", "iterations_median", "nv", "n_variables", "model"}``.
The state is the standing posture with small random joint offsets and velocities (seeded),
both soles in contact; the controller object is reused, as in a closed loop (warm start).
"""

from __future__ import annotations

import time

import numpy as np

from pushrec_cosim.wbc.controller import ControllerParams, WholeBodyController
from pushrec_cosim.wbc.qp import installed_solvers


def _model():
    """(pinocchio model, sole frames, standing q, model name)."""
    try:
        from pushrec_cosim.model.pinocchio_model import load_pinocchio, standing_configuration
        from pushrec_cosim.model.vh import build_vh
    except ImportError:
        import pinocchio as pin
        model = pin.buildSampleModelHumanoid()
        data = model.createData()
        q0 = pin.neutral(model)
        pin.framesForwardKinematics(model, data, q0)
        frames = {}
        for limb, body in (("left_foot", "lleg_effector_body"),
                           ("right_foot", "rleg_effector_body")):
            fid = model.getFrameId(body)
            f = model.frames[fid]
            name = limb.replace("_foot", "_sole")
            model.addFrame(pin.Frame(name, f.parentJoint, fid, f.placement,
                                     pin.FrameType.OP_FRAME))
            frames[limb] = name
        model.effortLimit[6:] = 300.0
        return model, frames, q0, "sample_humanoid"
    vh = build_vh()
    model, _ = load_pinocchio(vh)
    model.lowerPositionLimit[7:] = vh.lower_rad
    model.upperPositionLimit[7:] = vh.upper_rad
    model.effortLimit[6:] = vh.effort_Nm
    q0 = standing_configuration(model, vh)
    return model, dict(vh.sole_frames), np.asarray(q0, dtype=float), "vh"


def _stats(x: list[float]) -> tuple[float, float]:
    a = np.asarray(x)
    return float(np.median(a)), float(np.percentile(a, 90))


def bench_states(nv: int, q0: np.ndarray, n: int, seed: int = 0
                 ) -> list[tuple[np.ndarray, np.ndarray]]:
    """``n`` (q, v) states near the standing pose ``q0``: joints N(0, 0.01 rad), v N(0, 0.05)."""
    rng = np.random.default_rng(seed)
    states = []
    for _ in range(n):
        q = q0.copy()
        q[7:] += rng.normal(scale=0.01, size=nv - 6)
        states.append((q, rng.normal(scale=0.05, size=nv)))
    return states


def run(repeats: int = 200, seed: int = 0) -> list[dict]:
    """Time ``repeats`` control steps per installed solver (after 5 warm-up steps)."""
    model, frames, q0, name = _model()
    states = bench_states(model.nv, q0, repeats + 5, seed)
    contacts = dict.fromkeys(frames, True)
    out = []
    for solver in installed_solvers():
        ctrl = WholeBodyController(model, frames, ControllerParams(solver=solver))
        total, dyn, build, solve, iters = [], [], [], [], []
        for i, (q, v) in enumerate(states):
            t0 = time.perf_counter()
            o = ctrl.step(0.0, q, v, contacts)
            t1 = time.perf_counter()
            ctrl.dynamics.compute(q, v)
            t2 = time.perf_counter()
            if i >= 5:
                total.append(t1 - t0)
                dyn.append(t2 - t1)
                build.append(o.result.build_time_s)
                solve.append(o.result.solve_time_s)
                iters.append(o.result.iterations)
        med, p90 = _stats(total)
        out.append({
            "name": f"wbc_step_{solver}", "median_s": med, "p90_s": p90, "n": len(total),
            "dynamics_median_s": _stats(dyn)[0],
            "build_median_s": float(np.median(np.subtract(build, dyn))),
            "solve_median_s": _stats(solve)[0],
            # the contact set, cost terms and result: the step's median minus the parts'
            "rest_median_s": med - _stats(dyn)[0] - float(np.median(np.subtract(build, dyn)))
            - _stats(solve)[0],
            "iterations_median": float(np.median(iters)),
            "nv": int(model.nv), "n_variables": int(model.nv + 16 * len(frames)),
            "model": name, "default": solver == ControllerParams().solver,
        })
    return out


if __name__ == "__main__":  # pragma: no cover
    import json
    print(json.dumps(run(), indent=1))
