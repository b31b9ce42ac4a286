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

The step protocol's decision half (:class:`~pushrec_cosim.recovery.protocol.RunSession`:
fall, the monitor's observation, infeasible plan, summary) is the other masters', fed
after each step of h from a last-value observer through the one codec (:mod:`.codec`);
``trajectory`` holds the COM state at the controller's sampling points (to compare with
the FMPy run's time series). ``plant_engine`` sets the Plant FMU's parameter of that name
(e.g. the fake plant of the tests). Call :func:`run_ssp` in a subprocess (``python -m
pushrec_cosim.cosim.libcosim SSP_DIR [RUN_JSON_FILE [STEP_S [PLANT_ENGINE]]]``): libcosim
0.x may abort while freeing the Python FMUs at process exit. libcosimpy is a test
dependency (the ``dev`` extra); without it :func:`run_ssp` raises
:class:`~pushrec_cosim.errors.MissingExtra`.
"""

from __future__ import annotations

import dataclasses
import json
import os
import sys
import time
import zipfile
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pushrec_cosim.cosim.codec import decode_observation, decode_planner_output
from pushrec_cosim.cosim.interface import SOLES, UNITS
from pushrec_cosim.recovery.protocol import RunSession
from pushrec_cosim.recovery.roles import PlannerOutput

if TYPE_CHECKING:
    from pushrec_cosim.config.run import ResolvedRun
#: The one line :func:`run_ssp` gets without libcosimpy (the ``dev`` extra installs it).
LIBCOSIM_NEEDS = "running the SSP in OSP libcosim needs libcosimpy"


def unpack(ssp: Path, folder: Path) -> Path:
    """Extract the archive ``ssp`` into ``folder`` (returned): the SSP_DIR of :func:`run_ssp`."""
    with zipfile.ZipFile(ssp) as z:
        z.extractall(folder)
    return folder


def _outputs(unit: str, fmi_type: str) -> list[str]:
    return [n for v in UNITS[unit] if v.causality == "output" and v.type == fmi_type
            for n in v.names]


class _Reader:
    """One unit's non-String outputs from the last-value observer, by FMI name."""

    _GET = {"Real": "last_real_values", "Integer": "last_integer_values",
            "Boolean": "last_boolean_values"}

    def __init__(self, observer, index: int, vr: dict[str, int], unit: str) -> None:
        self.observer, self.index, self.vr = observer, index, vr
        self.names = {t: _outputs(unit, t) for t in self._GET}
        self.refs = {t: [vr[n] for n in names] for t, names in self.names.items()}

    def read(self) -> dict[str, object]:
        out: dict[str, object] = {}
        for t, get in self._GET.items():
            if self.names[t]:
                values = getattr(self.observer, get)(self.index, self.refs[t])
                out.update(zip(self.names[t], values, strict=True))
        return out

    def string(self, name: str) -> str:
        text = self.observer.last_string_values(self.index, [self.vr[name]])[0]
        return text.decode() if isinstance(text, bytes) else text


def run_ssp(ssp_dir: Path, run: ResolvedRun | None = None,
            step_s: float | None = None, plant_engine: str | None = None) -> dict:
    """Simulate the unpacked SSP and return the run summary.

    The SSP's bound run (or ``run``, overriding ``run_json``) at its communication step (or
    ``step_s``, s). The summary has also ``libcosim_ok``, ``step_s``, ``contacts`` (final)
    and ``trajectory`` (``t``, ``com``, ``com_vel`` at the multiples of the controller
    period). ``plant_engine``: the Plant FMU's parameter.
    """
    from pushrec_cosim.errors import require_extra

    require_extra("libcosimpy", LIBCOSIM_NEEDS, "dev")
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    from pushrec_cosim.config.run import ResolvedRun
    from pushrec_cosim.cosim.ssp import read_ssd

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
    if plant_engine is not None:
        ex.string_initial_value(idx["Plant"], vr["Plant"]["plant_engine"], plant_engine)
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    plant = _Reader(obs, idx["Plant"], vr["Plant"], "Plant")
    planner = _Reader(obs, idx["Planner"], vr["Planner"], "Planner")
    session, plan = RunSession(run, SOLES, time_decimals=3), PlannerOutput()
    monitor = session.monitor
    wall0 = time.perf_counter()
    n_steps = round(run.scenario.duration / h)
    t, com, com_vel, ok = 0.0, np.zeros(3), np.zeros(3), True
    traj: dict[str, list] = {"t": [], "com": [], "com_vel": []}
    stopped_set = False
    for k in range(1, n_steps + 1):
        if monitor.stopped and not stopped_set:
            manip.slave_boolean_values(idx["Planner"], [vr["Planner"]["stopped"]], [True])
            stopped_set = True
        if not ex.step(1):
            monitor.end(f"libcosim step failed at t={t:.3f} s: {ex.status()}")
            ok = False
            break
        t = k * h_ns * 1e-9
        state = decode_observation(plant.read(), t)
        com, com_vel = state.com_world, state.com_velocity_world
        if k % per_period == 0:
            traj["t"].append(t)
            traj["com"].append(com.tolist())
            traj["com_vel"].append(com_vel.tolist())
        if state.fallen:
            session.fell(dataclasses.replace(state, fall_reason=plant.string("fall_reason")))
            break
        values = planner.read()
        if values["infeasible"]:
            values["infeasible_reason"] = planner.string("infeasible_reason")
        if not session.planned(state, decode_planner_output(values, plan)):
            break
    summary = session.finish(t, com, com_vel, time.perf_counter() - wall0)
    summary["libcosim_ok"] = ok
    summary["step_s"] = h
    summary["contacts"] = {s: bool(obs.last_boolean_values(
        idx["Plant"], [vr["Plant"][f"{s}_contact"]])[0]) for s in SOLES}
    summary["trajectory"] = traj
    return summary


def main(argv: list[str]) -> None:
    """Command line of :func:`run_ssp`: prints ``LIBCOSIM <summary JSON>`` and exits.

    ``argv``: ``SSP_DIR [RUN_JSON_FILE [STEP_S [PLANT_ENGINE]]]`` (``python -m
    pushrec_cosim.cosim.libcosim ...``).
    """
    from pushrec_cosim.study.outcome import jsonable

    ssp_dir, run, step_s, engine = parse_args(argv)
    summary = run_ssp(ssp_dir, run, step_s, engine)
    sys.stdout.write("LIBCOSIM " + json.dumps(jsonable(summary)) + "\n")
    sys.stdout.flush()
    os._exit(0)  # skip libcosim's teardown of the Python FMUs (see the module docstring)


USAGE = "SSP_DIR [RUN_JSON_FILE [STEP_S [PLANT_ENGINE]]]"


def parse_args(argv: list[str]) -> tuple[Path, ResolvedRun | None, float | None, str | None]:
    """The arguments of :func:`main`, checked (StudySpecError naming the bad one)."""
    from pydantic import ValidationError

    from pushrec_cosim.config.run import ResolvedRun
    from pushrec_cosim.errors import StudySpecError

    if not 1 <= len(argv) <= 4:
        raise StudySpecError(f"expected {USAGE}, got {len(argv)} arguments", key="argv")
    ssp_dir = Path(argv[0])
    if not (ssp_dir / "SystemStructure.ssd").is_file():
        hint = (f"unpack it first ({ssp_dir} is the archive)" if ssp_dir.is_file() else
                f"unpack {ssp_dir / 'PushRecovery.ssp'} into a folder first"
                if (ssp_dir / "PushRecovery.ssp").is_file() else
                "give the folder of an unpacked PushRecovery.ssp")
        raise StudySpecError("not an unpacked SSP (no SystemStructure.ssd)", file=str(ssp_dir),
                             key="SSP_DIR", fix=hint)
    run = None
    if len(argv) > 1 and argv[1]:
        try:
            run = ResolvedRun.from_json(Path(argv[1]).read_text())
        except (OSError, ValueError, ValidationError) as exc:
            reason = exc.strerror if isinstance(exc, OSError) else "not a resolved run's JSON"
            raise StudySpecError(f"cannot read the run: {reason}", file=argv[1],
                                 key="RUN_JSON_FILE",
                                 fix="give a file holding ResolvedRun.to_json()") from None
    step_s = None
    if len(argv) > 2 and argv[2]:
        try:
            step_s = float(argv[2])
        except ValueError:
            step_s = None
        if step_s is None or not 0.0 < step_s < 1.0:
            raise StudySpecError(f"not a step in s: {argv[2]!r}", key="STEP_S",
                                 fix="give e.g. 0.001 (it must divide the controller period)")
    return ssp_dir, run, step_s, (argv[3] if len(argv) > 3 else None)


if __name__ == "__main__":
    from pushrec_cosim.errors import PushRecError

    try:
        main(sys.argv[1:])
    except PushRecError as exc:  # bad arguments, a missing extra: one line, as the CLI does
        sys.stderr.write(f"pushrec: {' '.join(str(exc).split())} (usage: python -m "
                         f"pushrec_cosim.cosim.libcosim {USAGE})\n")
        raise SystemExit(2) from None
