"""The FMI 2.0 call layer of the FMPy master: unzip cache, one checked FMU instance.

:class:`FMUInstance` wraps an FMPy ``FMU2Slave``: value references by name, a log
collector per instance, and two checked call paths (FMPy's high layer, :meth:`call`, and
the binary's C functions, :meth:`c_call`, for the per-step path). Any call that does not
return OK (or Warning), or that logged an Error, raises
:class:`~pushrec_cosim.errors.FMUCallError`; :func:`failure_reason` turns one into the
run's failure reason, in the in-process loop's words when the unit logged them.
"""

from __future__ import annotations

import ctypes
import zipfile
from pathlib import Path
from typing import Any

from pushrec_cosim.cosim.interface import UNITS
from pushrec_cosim.errors import FMUCallError, StudySpecError

#: Failure reasons the units log in the in-process loop's words.
KNOWN_REASONS = ("controller QP failed:", "plant diverged:", "planner infeasible")
STATUS_NAMES = {0: "fmi2OK", 1: "fmi2Warning", 2: "fmi2Discard", 3: "fmi2Error",
                4: "fmi2Fatal", 5: "fmi2Pending"}
_EXTRACTED: dict[tuple[str, float, int], tuple[str, Any]] = {}


def _extract(path: Path) -> tuple[str, Any]:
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
        self.messages: list[tuple[int, str]] = []  # (fmi2Status, message), Warning and worse
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        missing = [n for v in UNITS[name] for n in v.names if n not in self.vr]
        if missing:
            raise StudySpecError(f"{name}.fmu lacks variables {missing[:3]}", file=str(path),
                                 fix="rebuild it with `pushrec fmu build`")
        self.t = 0.0
        self._c_functions: dict[str, Any] = {}
        self._batch_functions: dict[str, Any] = {}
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
        """``fmu.<function>(...)``, checked: FMUCallError if it fails or logs an Error.

        ``function`` is of FMPy's high layer (``setReal``) or its C layer (``fmi2SetReal``).
        """
        from fmpy.fmi1 import FMICallException

        n = len(self.messages)
        fname = function if function.startswith("fmi2") else \
            f"fmi2{function[0].upper()}{function[1:]}"
        try:
            result = getattr(self.fmu, function)(*args, **kwargs)
        except FMICallException as exc:
            fname, status = exc.function, STATUS_NAMES.get(exc.status, exc.status)
        except Exception as exc:  # noqa: BLE001 - e.g. instantiate returned NULL
            status = f"{type(exc).__name__}: {exc}"
        else:
            if not any(s >= 3 for s, _ in self.messages[n:]):
                return result
            status = "fmi2OK but logged an fmi2Error"
        raise FMUCallError(self.name, fname, status, self.t,
                           log=[m for s, m in self.messages[n:] if s >= 3])

    def c_call(self, fname: str, *args) -> None:
        """The C function ``fname`` of the binary on this instance, checked as :meth:`call`.

        ``fname``: ``fmi2DoStep``, ``fmi2GetReal``, ...; ``args`` follow the component. The
        per-step path, without FMPy's Python wrapper (same argument types).
        """
        n = len(self.messages)
        f = self._c_functions.get(fname)
        if f is None:
            f = self._c_functions[fname] = getattr(self.fmu.dll, fname)
        status = f(self.fmu.component, *args)
        if status <= 1 and len(self.messages) == n:
            return
        self._check(fname, status, n)

    def batch_call(self, fname: str, vr_address: int, n: int, values_address: int) -> None:
        """``fname`` (``fmi2GetReal``, ``fmi2SetBoolean``...) on arrays given by address.

        Checked as :meth:`c_call`. The get/set of the exchange's batches: the function is
        bound once with plain pointer arguments, and keeps the GIL (the FMUs' binary serves
        their signals without Python; pythonfmu takes the GIL it already holds otherwise).
        """
        f = self._batch_functions.get(fname)
        if f is None:
            c = ctypes
            proto = c.PYFUNCTYPE(c.c_int, c.c_void_p, c.c_void_p, c.c_size_t, c.c_void_p)
            address = c.cast(getattr(self.fmu.dll, fname), c.c_void_p).value
            assert address is not None  # a symbol FMPy loaded
            f = proto(address)
            self._batch_functions[fname] = f
        n_msg = len(self.messages)
        status = f(self.fmu.component, vr_address, n, values_address)
        if status <= 1 and len(self.messages) == n_msg:
            return
        self._check(fname, status, n_msg)

    def _check(self, fname: str, status: int, n: int) -> None:
        """Raise FMUCallError if ``status`` failed or an Error was logged since message ``n``."""
        if status > 1:
            status_name: Any = STATUS_NAMES.get(status, status)
        elif not any(s >= 3 for s, _ in self.messages[n:]):
            return
        else:
            status_name = "fmi2OK but logged an fmi2Error"
        raise FMUCallError(self.name, fname, status_name, self.t,
                           log=[m for s, m in self.messages[n:] if s >= 3])

    def close(self) -> None:
        """Terminate and free the instance, best effort (after a failure either may fail)."""
        for f in ("terminate", "freeInstance"):
            try:
                getattr(self.fmu, f)()
            except Exception:  # noqa: BLE001, S110 - best effort after a failure
                pass

    def get_string(self, name: str) -> str:
        """The String variable ``name`` (checked as :meth:`call`)."""
        text = self.call("getString", [self.vr[name]])[0]
        return text.decode() if isinstance(text, bytes) else text


def failure_reason(exc: Exception) -> str:
    """The failure reason of a run ended by ``exc``: the unit's own words if it logged them.

    ``exc`` is an :class:`~pushrec_cosim.errors.FMUCallError` (its ``log``: the unit's
    Error messages); an exception without a ``log`` reads ``FMU call failed: <exc>``.
    """
    log = getattr(exc, "log", [])
    for msg in reversed(log):
        if msg.startswith(KNOWN_REASONS):
            return msg
    detail = f": {log[-1]}" if log else ""
    return f"FMU call failed: {exc}{detail}"
