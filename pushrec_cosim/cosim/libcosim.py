"""Run PushRecovery.ssp in OSP libcosim (``libcosimpy``), an engine that is not ours.

libcosim loads the FMUs with its own loader (FMI Library) in this Python process, so the
pythonfmu FMUs find libpython and the packages here. Its fixed-step master is Jacobi
type: every FMU steps [t, t + h] in parallel on the inputs of t, so the planner's command
reaches the controller one step later and the controller's torques reach the plant one
step later than with the FMPy master (Gauss-Seidel, :mod:`.master`): the trajectories
differ (one-period delay in the loop), the recovery should not. The Planner's
``stopped`` input is not connected in the SSP (false): successive support changes are
not cancelled by a full stop.

The summary uses the same :class:`~pushrec_cosim.recovery.monitor.RunMonitor` as the
other masters, fed after each step from a last-value observer. Call :func:`run_ssp` in a
subprocess (``python -m pushrec_cosim.cosim.libcosim SSP_DIR RUN_JSON``): libcosim 0.x may
abort while freeing the Python FMUs at process exit.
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
from pushrec_cosim.study.resolved import ResolvedRun


def unpack(ssp: Path, folder: Path) -> Path:
    with zipfile.ZipFile(ssp) as z:
        z.extractall(folder)
    return folder


def run_ssp(ssp_dir: Path, run: ResolvedRun | None = None) -> dict:
    """Simulate the SSP (its bound run, or ``run`` overriding ``run_json``); a summary."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    from pushrec_cosim.cosim.master import _PlannerView
    from pushrec_cosim.recovery.monitor import RunMonitor

    log_output_level(CosimLogLevel.ERROR)
    if run is None:
        from xml.etree import ElementTree as ET

        from pushrec_cosim.cosim.ssp import NS

        ssd = ET.parse(Path(ssp_dir) / "SystemStructure.ssd")
        run = ResolvedRun.from_json(ssd.find(f".//{{{NS['ssv']}}}String").get("value"))
    h_ns = round(run.method.controller_period * 1e9)
    ex = CosimExecution.from_ssp_file(str(ssp_dir), step_size=h_ns)
    idx = {u: ex.slave_index_from_instance_name(u) for u in ("Plant", "Controller", "Planner")}
    vr = {u: {v.name.decode(): v.reference for v in ex.slave_variables(i)}
          for u, i in idx.items()}
    manip = CosimManipulator.create_override()
    ex.add_manipulator(manip)
    for u, i in idx.items():  # the run of this test, whatever the SSP binds
        ex.string_initial_value(i, vr[u]["run_json"], run.to_json())
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    monitor, view = RunMonitor(run), _PlannerView()
    wall0 = time.perf_counter()
    n_steps = round(run.scenario.duration / run.method.controller_period)
    t, com, com_vel, ok = 0.0, np.zeros(3), np.zeros(3), True
    p_real = [vr["Plant"][f"{n}[{k}]"] for n in ("com", "com_vel") for k in (1, 2, 3)]
    names_r = ["command_P[1]", "command_P[2]", "command_P[3]", "command_normal[1]",
               "command_normal[2]", "command_normal[3]", "command_lift_off",
               "command_step_time", "command_mu", "touchdown_position[1]",
               "touchdown_position[2]", "touchdown_position[3]", "offline_time"]
    names_i = ["command_id", "command_limb", "swing_limb"]
    names_b = ["landed", "has_touchdown", "infeasible"]
    pl = idx["Planner"]
    for k in range(1, n_steps + 1):
        if monitor.stopped:
            manip.slave_boolean_variable_override(pl, [vr["Planner"]["stopped"]], [True])
        if not ex.step(1):
            monitor.end(f"libcosim step failed at t={t:.2f} s: {ex.status()}")
            ok = False
            break
        t = k * run.method.controller_period
        pr = obs.last_real_values(idx["Plant"], p_real)
        com, com_vel = np.array(pr[:3]), np.array(pr[3:])
        if obs.last_boolean_values(idx["Plant"], [vr["Plant"]["fallen"]])[0]:
            monitor.end(f"fall at t={t:.2f} s")
            break
        vals = dict(zip(names_r, obs.last_real_values(pl, [vr["Planner"][n] for n in names_r]),
                        strict=True))
        vals |= dict(zip(names_i, obs.last_integer_values(pl, [vr["Planner"][n]
                                                               for n in names_i]), strict=True))
        vals |= dict(zip(names_b, obs.last_boolean_values(pl, [vr["Planner"][n]
                                                               for n in names_b]), strict=True))
        plan = view.update(vals)
        monitor.observe(t, com, com_vel, plan)
        if vals["infeasible"]:
            monitor.end("planner infeasible")
            break
    summary = monitor.finish(t, com, com_vel, time.perf_counter() - wall0)
    summary["libcosim_ok"] = ok
    summary["contacts"] = {s: bool(obs.last_boolean_values(
        idx["Plant"], [vr["Plant"][f"{s}_contact"]])[0]) for s in SOLES}
    return summary


def main(argv: list[str]) -> None:
    """``python -m pushrec_cosim.cosim.libcosim SSP_DIR [RUN_JSON_FILE]``: JSON summary."""
    from pushrec_cosim.study.outcome import jsonable

    run = ResolvedRun.from_json(Path(argv[1]).read_text()) if len(argv) > 1 else None
    summary = run_ssp(Path(argv[0]), run)
    sys.stdout.write("LIBCOSIM " + json.dumps(jsonable(summary)) + "\n")
    sys.stdout.flush()
    os._exit(0)  # skip libcosim's teardown of the Python FMUs (see the module docstring)


if __name__ == "__main__":
    main(sys.argv[1:])
