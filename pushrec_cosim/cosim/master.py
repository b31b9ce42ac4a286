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

from pushrec_cosim.config.run import ResolvedRun
from pushrec_cosim.cosim.interface import SOLES, UNITS, connections, limb_name, var_type
from pushrec_cosim.errors import FMUCallError, StudySpecError
from pushrec_cosim.plant.base import PlantObservation
from pushrec_cosim.recovery.log import RunLog
from pushrec_cosim.recovery.loop import RecoveryResult
from pushrec_cosim.recovery.monitor import RunMonitor
from pushrec_cosim.recovery.units import PlannerOutput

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
        """``fmu.<function>(...)`` (FMPy's high layer, ``setReal``, or its C layer,
        ``fmi2SetReal``); FMUCallError if it fails or logs an Error."""
        from fmpy.fmi1 import FMICallException

        n = len(self.messages)
        fname = function if function.startswith("fmi2") else \
            f"fmi2{function[0].upper()}{function[1:]}"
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

    def c_call(self, fname: str, *args) -> None:
        """The C function ``fname`` of the binary (``fmi2DoStep``, ``fmi2GetReal``, ...)
        on this instance, ``args`` after the component: the per-step path, without FMPy's
        Python wrapper (same argument types), checked as :meth:`call`."""
        n = len(self.messages)
        status = getattr(self.fmu.dll, fname)(self.fmu.component, *args)
        if status > 1:
            status = _STATUS.get(status, status)
        elif len(self.messages) == n or not any(s >= 3 for s, _ in self.messages[n:]):
            return
        else:
            status = "fmi2OK but logged an fmi2Error"
        raise FMUCallError(self.name, fname, status, self.t,
                           log=[m for s, m in self.messages[n:] if s >= 3])

    def close(self) -> None:
        for f in ("terminate", "freeInstance"):
            try:
                getattr(self.fmu, f)()
            except Exception:  # noqa: BLE001, S110 - best effort after a failure
                pass


_CTYPES = {}  # FMI type -> (ctypes value type, numpy dtype), filled on first use


def _ctypes_of(t: str):
    if not _CTYPES:
        from fmpy.fmi2 import fmi2Boolean, fmi2Integer, fmi2Real

        _CTYPES.update({"Real": (fmi2Real, np.float64), "Integer": (fmi2Integer, np.int32),
                        "Boolean": (fmi2Boolean, np.int32)})
    return _CTYPES[t]


class _Batch:
    """The value references of one get/set call and its value buffer (a ctypes array, with
    a numpy view), allocated once: one FMI call per unit, type and step."""

    def __init__(self, t: str, vrs: list[int]) -> None:
        from fmpy.fmi2 import fmi2ValueReference

        ctype, dtype = _ctypes_of(t)
        self.type, self.n = t, len(vrs)
        self.get, self.set = f"fmi2Get{t}", f"fmi2Set{t}"
        self.vr = (fmi2ValueReference * self.n)(*vrs)
        self.buffer = (ctype * self.n)()
        self.view = np.ctypeslib.as_array(self.buffer).view(dtype)
        self.sent: bytes | None = None  # the values of the last set call


class _Signals:
    """One unit's scalars by FMI name (``q[3]``, ``fallen``), read and written in place in
    the batches' buffers (Real as float, Integer and Boolean as int)."""

    def __init__(self, index: dict[str, tuple[np.ndarray, int]]) -> None:
        self.index = index

    def __getitem__(self, name: str):
        a, i = self.index[name]
        return a[i].item()

    def __setitem__(self, name: str, value) -> None:
        a, i = self.index[name]
        a[i] = value

    def update(self, values: dict[str, object]) -> None:
        for name, value in values.items():
            self[name] = value

    def vec(self, name: str, n: int) -> np.ndarray:
        """Elements ``name[1..n]`` as a new float array (one slice: vectors are contiguous)."""
        a, i = self.index[f"{name}[1]"]
        return np.array(a[i:i + n], dtype=float)


class _Exchange:
    """The signals between the units: per unit and type one batch of outputs (read after
    the unit's step) and one of inputs (gathered from the others' outputs; a set call is
    skipped when its values, compared bit for bit, are those already set). The Planner's
    unconnected ``stopped`` input is set by the master (``extra``)."""

    def __init__(self, units: dict[str, FMUInstance]) -> None:
        self.units = units
        self.outputs: dict[str, list[_Batch]] = {}
        self.values: dict[str, _Signals] = {}
        for name, variables in UNITS.items():
            by_type: dict[str, list[str]] = {}
            for v in variables:
                if v.causality == "output" and v.type != "String":
                    by_type.setdefault(v.type, []).extend(v.names)
            index: dict[str, tuple[np.ndarray, int]] = {}
            batches = []
            for t, names in by_type.items():
                b = _Batch(t, [units[name].vr[n] for n in names])
                batches.append(b)
                index.update((n, (b.view, i)) for i, n in enumerate(names))
            self.outputs[name], self.values[name] = batches, _Signals(index)
        wired: dict[str, dict[str, list[tuple[str, str, str]]]] = {}
        for src, out, dst, inp in connections():
            wired.setdefault(dst, {}).setdefault(var_type(dst, inp), []).append((src, out, inp))
        # dst -> [(batch, [(source view, source indices, batch indices)])]
        self.inputs: dict[str, list[tuple[_Batch, list[tuple]]]] = {}
        self.extra: dict[str, dict[str, tuple[_Batch, int]]] = {}
        for dst, variables in UNITS.items():
            free = {}
            for v in variables:
                if v.causality == "input" and v.type != "String":
                    for n in v.names:
                        free[n] = v.type
            for items in wired.get(dst, {}).values():
                for _, _, inp in items:
                    free.pop(inp, None)
            for t in dict.fromkeys([*wired.get(dst, {}), *free.values()]):
                items = wired.get(dst, {}).get(t, [])
                extras = [n for n, tt in free.items() if tt == t]
                b = _Batch(t, [units[dst].vr[inp] for _, _, inp in items]
                           + [units[dst].vr[n] for n in extras])
                gathers = []
                for src in dict.fromkeys(s for s, _, _ in items):
                    at = [(k, self.values[src].index[out]) for k, (s, out, _) in
                          enumerate(items) if s == src]
                    view = at[0][1][0]
                    if any(a is not view for _, (a, _) in at):
                        raise TypeError(f"{src} -> {dst}: {t} inputs fed by outputs of "
                                        "another type")
                    gathers.append((view, np.array([i for _, (_, i) in at], dtype=np.intp),
                                    np.array([k for k, _ in at], dtype=np.intp)))
                self.inputs.setdefault(dst, []).append((b, gathers))
                for j, n in enumerate(extras):
                    self.extra.setdefault(dst, {})[n] = (b, len(items) + j)

    def read(self, unit: str) -> _Signals:
        u = self.units[unit]
        for b in self.outputs[unit]:
            u.c_call(b.get, b.vr, b.n, b.buffer)
        return self.values[unit]

    def feed(self, unit: str, extra: dict[str, object] | None = None) -> None:
        u = self.units[unit]
        for name, value in (extra or {}).items():
            b, i = self.extra[unit][name]
            b.view[i] = value
        for b, gathers in self.inputs.get(unit, ()):
            for view, src_idx, dst_idx in gathers:
                b.view[dst_idx] = view[src_idx]
            data = b.view.tobytes()
            if data != b.sent:
                b.sent = None  # not known to be set if the call fails
                u.c_call(b.set, b.vr, b.n, b.buffer)
                b.sent = data


def _vec(vals, name: str, n: int) -> np.ndarray:
    if isinstance(vals, _Signals):
        return vals.vec(name, n)
    return np.array([vals[f"{name}[{i}]"] for i in range(1, n + 1)], dtype=float)


def _observation(t: float, p, fall_reason: str) -> PlantObservation:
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
                planner.c_call("fmi2DoStep", t, h, 1)
                pv = ex.read("Planner")
                plan = view.update(pv)
                monitor.observe(t, obs.com_world, obs.com_velocity_world, plan)
                if pv["infeasible"]:
                    reason = planner.call("getString", [planner.vr["infeasible_reason"]])[0]
                    monitor.end(reason.decode() if isinstance(reason, bytes) else reason)
                    break
                ex.feed("Controller")
                controller.c_call("fmi2DoStep", t, h, 1)
                cv = ex.read("Controller")
                log.append(obs, float(cv["e_kcom"]), float(cv["e_kint"]),
                           _vec(cv, "tau", 39))
                if (stop_early and monitor.stopped) or t >= run.scenario.duration - 1e-9:
                    break
                ex.feed("Plant")
                plant.c_call("fmi2DoStep", t, h, 1)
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
