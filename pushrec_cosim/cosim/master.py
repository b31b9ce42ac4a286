"""The FMPy master: one run through Plant.fmu, Controller.fmu and Planner.fmu.

Fixed step, communication step h = the controller period, Gauss-Seidel in the order of the
in-process loop (:mod:`pushrec_cosim.recovery.loop`), so that both give the same
trajectories. At each communication point t (the plant's outputs are the state at t):

1. a fall ends the run (the plant's ``fallen`` / ``fall_reason``);
2. Planner inputs <- Plant (q, COM state, contacts, sole fz), Controller (established
   contacts of the previous step; all soles at t = 0) and the monitor (``stopped``);
   ``Planner.doStep(t, h)``; its outputs are the decisions for t;
3. :class:`~pushrec_cosim.recovery.monitor.RunMonitor` observes t; an infeasible plan
   ends the run;
4. Controller inputs <- Plant (q, v, contacts) and Planner (the command);
   ``Controller.doStep(t, h)``; its outputs are the torques for [t, t + h];
5. the :class:`~pushrec_cosim.recovery.log.RunLog` row of t; the end of the duration
   (or, with ``stop_early``, the full stop) ends the run;
6. Plant inputs <- Controller (tau); ``Plant.doStep(t, h)`` integrates to t + h.

Any FMI call that does not return OK (or Warning) raises
:class:`~pushrec_cosim.errors.FMUCallError` (FMU, function, status, time) inside the loop;
the run ends there and is recorded as failed with the FMU's logged reason (``controller
QP failed: ...``, ``plant diverged: ...``, as the in-process loop words it) or the error.
"""

from __future__ import annotations

import json
import time
import zipfile
from pathlib import Path

import numpy as np

from pushrec_cosim.cosim.interface import SOLES, UNITS, connections, limb_name, var_type
from pushrec_cosim.errors import FMUCallError, StudySpecError
from pushrec_cosim.plant.base import PlantObservation
from pushrec_cosim.recovery.log import RunLog
from pushrec_cosim.recovery.loop import RecoveryResult
from pushrec_cosim.recovery.monitor import RunMonitor
from pushrec_cosim.recovery.units import PlannerOutput
from pushrec_cosim.study.resolved import ResolvedRun

#: Failure reasons the units log in the in-process loop's words.
_KNOWN_REASONS = ("controller QP failed:", "plant diverged:", "planner infeasible")
_STATUS = {0: "fmi2OK", 1: "fmi2Warning", 2: "fmi2Discard", 3: "fmi2Error", 4: "fmi2Fatal",
           5: "fmi2Pending"}
_EXTRACTED: dict[tuple[str, float, int], tuple[str, object]] = {}


def _extract(path: Path) -> tuple[str, object]:
    """Unzip an FMU once per process (keyed by path, mtime, size); (dir, modelDescription)."""
    import tempfile

    from fmpy import extract, read_model_description

    if not path.is_file():
        raise StudySpecError(f"FMU {path} not found", file=str(path),
                             fix="build the FMUs with `pushrec fmu build --out DIR`")
    st = path.stat()
    key = (str(path.resolve()), st.st_mtime, st.st_size)
    if key not in _EXTRACTED:
        try:
            md = read_model_description(str(path), validate=False)
            unzip = extract(str(path), unzipdir=tempfile.mkdtemp(prefix=f"fmu_{path.stem}_"))
        except (zipfile.BadZipFile, OSError, KeyError, ValueError, Exception) as exc:
            raise StudySpecError(f"not a valid FMU ({type(exc).__name__}: "
                                 f"{' '.join(str(exc).split())})", file=str(path),
                                 fix="rebuild it with `pushrec fmu build`") from None
        _EXTRACTED[key] = (unzip, md)
    return _EXTRACTED[key]


class FMUInstance:
    """One FMU2Slave with its value references, a log collector and checked calls."""

    def __init__(self, name: str, path: Path) -> None:
        from fmpy.fmi2 import FMU2Slave

        unzip, md = _extract(path)
        self.name = name
        self.messages: list[str] = []
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        missing = [n for v in UNITS[name] for n in v.names if n not in self.vr]
        if missing:
            raise StudySpecError(f"{name}.fmu lacks variables {missing[:3]}", file=str(path),
                                 fix="rebuild it with `pushrec fmu build`")
        self.t = 0.0
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip, instanceName=name,
                             modelIdentifier=md.coSimulation.modelIdentifier)
        self._callbacks = self._make_callbacks()
        self.call("instantiate", callbacks=self._callbacks, loggingOn=True)

    def _make_callbacks(self):
        from fmpy import calloc, free
        from fmpy.fmi2 import (
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
        )

        def logger(component, instance, status, category, message):
            if status > 0:  # warnings and worse: kept for the failure reason
                self.messages.append((int(status), message.decode("utf-8", "replace")))

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(logger)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        # No fmpy.logging.addLoggerProxy: its one global slot would send every FMU's
        # messages to the last instance. pythonfmu passes ready-made messages.
        self._logger = logger  # keep the callback alive
        return cb

    def call(self, function: str, *args, **kwargs):
        """``fmu.<function>(...)``; FMUCallError if it fails or logs an Error."""
        from fmpy.fmi1 import FMICallException

        n = len(self.messages)
        fname = f"fmi2{function[0].upper()}{function[1:]}"
        try:
            result = getattr(self.fmu, function)(*args, **kwargs)
        except FMICallException as exc:
            fname, status = exc.function, _STATUS.get(exc.status, exc.status)
        except Exception as exc:  # noqa: BLE001 - e.g. instantiate returned NULL
            status = f"{type(exc).__name__}: {exc}"
        else:
            if not any(s >= 3 for s, _ in self.messages[n:]):
                return result
            status = "fmi2OK but logged an fmi2Error"
        raise FMUCallError(self.name, fname, status, self.t,
                           log=[m for s, m in self.messages[n:] if s >= 3])

    def close(self) -> None:
        for f in ("terminate", "freeInstance"):
            try:
                getattr(self.fmu, f)()
            except Exception:  # noqa: BLE001, S110 - best effort after a failure
                pass


class _Exchange:
    """Value references of one unit's inputs fed from the others' outputs, by type."""

    def __init__(self, units: dict[str, FMUInstance]) -> None:
        self.units = units
        self.outputs: dict[str, dict[str, list[str]]] = {}  # unit -> type -> names
        for name, variables in UNITS.items():
            by_type: dict[str, list[str]] = {}
            for v in variables:
                if v.causality == "output" and v.type != "String":
                    by_type.setdefault(v.type, []).extend(v.names)
            self.outputs[name] = by_type
        self.inputs: dict[str, dict[str, list[tuple[str, str, int]]]] = {}
        for src, out, dst, inp in connections():
            t = var_type(dst, inp)
            self.inputs.setdefault(dst, {}).setdefault(t, []).append(
                (src, out, units[dst].vr[inp]))
        self.values: dict[str, dict[str, object]] = {u: {} for u in UNITS}

    def read(self, unit: str) -> dict[str, object]:
        u, vals = self.units[unit], self.values[unit]
        for t, names in self.outputs[unit].items():
            got = u.call(f"get{t}", [u.vr[n] for n in names])
            vals.update(zip(names, got, strict=True))
        return vals

    def feed(self, unit: str, extra: dict[str, object] | None = None) -> None:
        u = self.units[unit]
        for t, items in self.inputs.get(unit, {}).items():
            vrs = [vr for _, _, vr in items]
            values = [self.values[src][out] for src, out, _ in items]
            if extra:
                for name, value in extra.items():
                    if var_type(unit, name) == t:
                        vrs.append(u.vr[name])
                        values.append(value)
            u.call(f"set{t}", vrs, values)
        for name, value in (extra or {}).items():
            t = var_type(unit, name)
            if t not in self.inputs.get(unit, {}):
                u.call(f"set{t}", [u.vr[name]], [value])


def _vec(vals: dict[str, object], name: str, n: int) -> np.ndarray:
    return np.array([vals[f"{name}[{i}]"] for i in range(1, n + 1)], dtype=float)


def _observation(t: float, p: dict[str, object], fall_reason: str) -> PlantObservation:
    return PlantObservation(
        time_s=t, q=_vec(p, "q", 46), v=_vec(p, "v", 45), com_world=_vec(p, "com", 3),
        com_velocity_world=_vec(p, "com_vel", 3),
        sole_in_contact={s: bool(p[f"{s}_contact"]) for s in SOLES},
        sole_wrench_world={s: _vec(p, f"{s}_wrench", 6) for s in SOLES},
        sole_cop_world=dict.fromkeys(SOLES), touching_links=(), fallen=bool(p["fallen"]),
        fall_reason=fall_reason or None)


class _PlannerView:
    """The Planner FMU's outputs as the :class:`PlannerOutput` the monitor reads."""

    def __init__(self) -> None:
        self.out = PlannerOutput()

    def update(self, vals: dict[str, object]) -> PlannerOutput:
        from pushrec_cosim.wbc import SupportChangeCommand

        o = self.out
        cid = int(vals["command_id"])
        if cid != o.command_id:
            o.command_id = cid
            o.command = SupportChangeCommand(
                limb=limb_name(int(vals["command_limb"])),
                target_position_world=tuple(float(vals[f"command_P[{i}]"]) for i in (1, 2, 3)),
                target_normal_world=tuple(float(vals[f"command_normal[{i}]"])
                                          for i in (1, 2, 3)),
                lift_off_s=float(vals["command_lift_off"]),
                step_time_s=float(vals["command_step_time"]), mu=float(vals["command_mu"]))
        o.swing_limb = limb_name(int(vals["swing_limb"]))
        o.landed = bool(vals["landed"])
        if vals["has_touchdown"]:
            o.touchdown_position = _vec(vals, "touchdown_position", 3)
        o.offline_time_s = float(vals["offline_time"])
        return o


def run_fmu(run: ResolvedRun, *, fmu_dir: Path | str | None = None,
            stop_early: bool = False) -> RecoveryResult:
    """Simulate one run through the FMUs (see the module docstring).

    ``fmu_dir`` holds Plant.fmu, Controller.fmu, Planner.fmu (default: built once into a
    cache, see :func:`pushrec_cosim.cosim.build.ensure_fmus`). Bad FMU files raise
    :class:`~pushrec_cosim.errors.StudySpecError` before the run; a failing FMU call
    during the run is a result (``fall_reason``), not an exception.
    """
    from pushrec_cosim.cosim.build import ensure_fmus

    wall0 = time.perf_counter()
    folder = ensure_fmus(fmu_dir)
    h = run.method.controller_period
    n_sub = run.plant.steps_per_period
    dt = run.plant.time_step
    monitor = RunMonitor(run)
    log = RunLog(SOLES)
    units: dict[str, FMUInstance] = {}
    plans: list[dict] = []
    t = 0.0
    obs = None
    try:
        for name in ("Plant", "Controller", "Planner"):
            units[name] = FMUInstance(name, folder / f"{name}.fmu")
        ex = _Exchange(units)
        run_json = run.to_json()
        for u in units.values():
            u.call("setupExperiment", startTime=0.0)
            u.call("enterInitializationMode")
            u.call("setString", [u.vr["run_json"]], [run_json])
            u.call("exitInitializationMode")
        plant, planner, controller = units["Plant"], units["Planner"], units["Controller"]
        view = _PlannerView()
        ex.values["Controller"].update({f"{s}_established": True for s in SOLES})
        k = 0
        p = ex.read("Plant")
        obs = _observation(t, p, "")
        try:
            while True:
                t = (k * n_sub) * dt  # the plant's own clock (step count x time step)
                for u in units.values():
                    u.t = t
                if obs.fallen:
                    reason = plant.call("getString", [plant.vr["fall_reason"]])[0]
                    reason = reason.decode() if isinstance(reason, bytes) else reason
                    monitor.end(f"fall at t={t:.2f} s: {reason}")
                    break
                ex.feed("Planner", {"stopped": monitor.stopped})
                planner.call("doStep", t, h)
                pv = ex.read("Planner")
                plan = view.update(pv)
                monitor.observe(t, obs.com_world, obs.com_velocity_world, plan)
                if pv["infeasible"]:
                    reason = planner.call("getString", [planner.vr["infeasible_reason"]])[0]
                    monitor.end(reason.decode() if isinstance(reason, bytes) else reason)
                    break
                ex.feed("Controller")
                controller.call("doStep", t, h)
                cv = ex.read("Controller")
                log.append(obs, float(cv["e_kcom"]), float(cv["e_kint"]),
                           _vec(cv, "tau", 39))
                if (stop_early and monitor.stopped) or t >= run.scenario.duration - 1e-9:
                    break
                ex.feed("Plant")
                plant.call("doStep", t, h)
                k += 1
                p = ex.read("Plant")
                obs = _observation((k * n_sub) * dt, p, "")
        except FMUCallError as exc:
            monitor.end(_reason(exc))
        finally:
            plans = _plans(units.get("Planner"))
    finally:
        for u in units.values():
            u.close()
    if obs is None:
        raise StudySpecError("no plant output", key="fmu")
    summary = monitor.finish(obs.time_s, obs.com_world, obs.com_velocity_world,
                             time.perf_counter() - wall0)
    return RecoveryResult(summary, log.frame(), plans)


def _reason(exc: FMUCallError) -> str:
    """The failure reason of a run: the unit's own words if it logged them."""
    log = getattr(exc, "log", [])
    for msg in reversed(log):
        if msg.startswith(_KNOWN_REASONS):
            return msg
    detail = f": {log[-1]}" if log else ""
    return f"FMU call failed: {exc}{detail}"


def _plans(planner: FMUInstance | None) -> list[dict]:
    if planner is None:
        return []
    try:
        text = planner.call("getString", [planner.vr["plans_json"]])[0]
    except FMUCallError:
        return []
    text = text.decode() if isinstance(text, bytes) else text
    return json.loads(text) if text else []
