"""Run PushRecovery.ssp in OSP libcosim (``libcosimpy``), an engine that is not ours.

libcosim loads the FMUs with its own loader (FMI Library) in this Python process, so the
pythonfmu FMUs find libpython and the packages here. Its fixed-step master is Jacobi
type: every FMU steps [t, t + h] in parallel on the inputs of t, and the outputs are
passed on after the step. With h the SSP's communication step
(:func:`.ssp.communication_step`, the physics step, 0.001 s) and the Controller FMU
computing new torques only at multiples of its period T and when a new command arrives
(held in between), the torques computed from the state at k T act on the plant over
[k T + h, (k + 1) T + h] instead of [k T, (k + 1) T] (FMPy master, Gauss-Seidel,
:mod:`.master`), and the planner's command made at t is taken by the controller at t + h:
a delay of one communication step, not one period (with h = T the whole-body QP fails on
Table IV).

The Planner's ``stopped`` input, the one input no connection feeds, is set from the run
monitor through an override manipulator, as the FMPy master does.

The summary uses the same :class:`~pushrec_cosim.recovery.monitor.RunMonitor` as the
other masters, fed after each step from a last-value observer; ``trajectory`` holds the
COM state at the controller's sampling points (to compare with the FMPy run's time
series). Call :func:`run_ssp` in a subprocess (``python -m pushrec_cosim.cosim.libcosim
SSP_DIR [RUN_JSON_FILE [STEP_S]]``): libcosim 0.x may abort while freeing the Python FMUs
at process exit.
"""

from __future__ import annotations

import json
import os
import sys
import time
import zipfile
from pathlib import Path

import numpy as np

from pushrec_cosim.cosim.interface import SOLES
from pushrec_cosim.config.run import ResolvedRun

_NAMES_R = ("command_P[1]", "command_P[2]", "command_P[3]", "command_normal[1]",
            "command_normal[2]", "command_normal[3]", "command_lift_off",
            "command_step_time", "command_mu", "touchdown_position[1]",
            "touchdown_position[2]", "touchdown_position[3]", "offline_time")
_NAMES_I = ("command_id", "command_limb", "swing_limb")
_NAMES_B = ("landed", "has_touchdown", "infeasible")


def unpack(ssp: Path, folder: Path) -> Path:
    with zipfile.ZipFile(ssp) as z:
        z.extractall(folder)
    return folder


def run_ssp(ssp_dir: Path, run: ResolvedRun | None = None,
            step_s: float | None = None) -> dict:
    """Simulate the unpacked SSP: its bound run (or ``run``, overriding ``run_json``) at
    its communication step (or ``step_s``, s); the run summary plus ``libcosim_ok``,
    ``step_s``, ``contacts`` (final) and ``trajectory`` (``t``, ``com``, ``com_vel`` at the
    multiples of the controller period)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    from pushrec_cosim.cosim.codec import decode_planner_output
    from pushrec_cosim.cosim.ssp import read_ssd
    from pushrec_cosim.recovery.monitor import RunMonitor

    log_output_level(CosimLogLevel.ERROR)
    bound_json, ssp_step = read_ssd(ssp_dir)
    run = run or ResolvedRun.from_json(bound_json)
    h = ssp_step if step_s is None else float(step_s)
    period = run.method.controller_period
    per_period = round(period / h)
    if per_period < 1 or abs(per_period * h - period) > 1e-9:
        raise ValueError(f"communication step {h} s does not divide the controller period "
                         f"{period} s")
    h_ns = round(h * 1e9)
    ex = CosimExecution.from_ssp_file(str(ssp_dir), step_size=h_ns)
    idx = {u: ex.slave_index_from_instance_name(u) for u in ("Plant", "Controller", "Planner")}
    vr = {u: {v.name.decode(): v.reference for v in ex.slave_variables(i)}
          for u, i in idx.items()}
    manip = CosimManipulator.create_override()
    ex.add_manipulator(manip)
    for u, i in idx.items():  # the run of this call, whatever the SSP binds
        ex.string_initial_value(i, vr[u]["run_json"], run.to_json())
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    monitor, view = RunMonitor(run), _PlannerView()
    wall0 = time.perf_counter()
    n_steps = round(run.scenario.duration / h)
    t, com, com_vel, ok = 0.0, np.zeros(3), np.zeros(3), True
    pi, pl = idx["Plant"], idx["Planner"]
    p_real = [vr["Plant"][f"{n}[{k}]"] for n in ("com", "com_vel") for k in (1, 2, 3)]
    pl_r = [vr["Planner"][n] for n in _NAMES_R]
    pl_i = [vr["Planner"][n] for n in _NAMES_I]
    pl_b = [vr["Planner"][n] for n in _NAMES_B]
    traj: dict[str, list] = {"t": [], "com": [], "com_vel": []}
    stopped_set = False
    for k in range(1, n_steps + 1):
        if monitor.stopped and not stopped_set:
            manip.slave_boolean_values(pl, [vr["Planner"]["stopped"]], [True])
            stopped_set = True
        if not ex.step(1):
            monitor.end(f"libcosim step failed at t={t:.3f} s: {ex.status()}")
            ok = False
            break
        t = k * h_ns * 1e-9
        pr = obs.last_real_values(pi, p_real)
        com, com_vel = np.array(pr[:3]), np.array(pr[3:])
        if k % per_period == 0:
            traj["t"].append(t)
            traj["com"].append(com.tolist())
            traj["com_vel"].append(com_vel.tolist())
        if obs.last_boolean_values(pi, [vr["Plant"]["fallen"]])[0]:
            reason = obs.last_string_values(pi, [vr["Plant"]["fall_reason"]])[0]
            reason = reason.decode() if isinstance(reason, bytes) else reason
            monitor.end(f"fall at t={t:.3f} s: {reason}")
            break
        vals = dict(zip(_NAMES_R, obs.last_real_values(pl, pl_r), strict=True))
        vals |= dict(zip(_NAMES_I, obs.last_integer_values(pl, pl_i), strict=True))
        vals |= dict(zip(_NAMES_B, obs.last_boolean_values(pl, pl_b), strict=True))
        plan = view.update(vals)
        monitor.observe(t, com, com_vel, plan)
        if vals["infeasible"]:
            monitor.end("planner infeasible")
            break
    summary = monitor.finish(t, com, com_vel, time.perf_counter() - wall0)
    summary["libcosim_ok"] = ok
    summary["step_s"] = h
    summary["contacts"] = {s: bool(obs.last_boolean_values(
        pi, [vr["Plant"][f"{s}_contact"]])[0]) for s in SOLES}
    summary["trajectory"] = traj
    return summary


def main(argv: list[str]) -> None:
    """``python -m pushrec_cosim.cosim.libcosim SSP_DIR [RUN_JSON_FILE [STEP_S]]``: prints
    ``LIBCOSIM <summary JSON>``."""
    from pushrec_cosim.study.outcome import jsonable

    run = ResolvedRun.from_json(Path(argv[1]).read_text()) if len(argv) > 1 else None
    step_s = float(argv[2]) if len(argv) > 2 else None
    summary = run_ssp(Path(argv[0]), run, step_s)
    sys.stdout.write("LIBCOSIM " + json.dumps(jsonable(summary)) + "\n")
    sys.stdout.flush()
    os._exit(0)  # skip libcosim's teardown of the Python FMUs (see the module docstring)


if __name__ == "__main__":
    main(sys.argv[1:])
