"""The signals between the FMUs of the FMPy master: ctypes buffers and their wiring.

Per unit and FMI type, one :class:`Batch` of outputs (one ``fmi2Get<Type>`` after the
unit's step) and one of inputs (one ``fmi2Set<Type>`` before it), allocated once, with
numpy views; :class:`Signals` reads and writes one unit's scalars by FMI name in those
buffers; :class:`Exchange` wires the connections of :func:`~.interface.connections`.
"""

from __future__ import annotations

import ctypes
from typing import Any

import numpy as np

from pushrec_cosim.cosim.codec import scalars
from pushrec_cosim.cosim.fmi import FMUInstance
from pushrec_cosim.cosim.interface import UNITS, connections, var_type

#: FMI type -> (ctypes value type, numpy dtype), filled on first use
_CTYPES: dict[str, tuple[Any, type[np.generic]]] = {}


def _ctypes_of(t: str) -> tuple[Any, type[np.generic]]:
    if not _CTYPES:
        from fmpy.fmi2 import fmi2Boolean, fmi2Integer, fmi2Real

        _CTYPES.update({"Real": (fmi2Real, np.float64), "Integer": (fmi2Integer, np.int32),
                        "Boolean": (fmi2Boolean, np.int32)})
    return _CTYPES[t]


class Batch:
    """The value references of one get/set call and its value buffer, allocated once.

    The buffer is a ctypes array with a numpy view: one FMI call per unit, type and step.
    """

    def __init__(self, t: str, vrs: list[int]) -> None:
        from fmpy.fmi2 import fmi2ValueReference

        ctype, dtype = _ctypes_of(t)
        self.type, self.n = t, len(vrs)
        self.get, self.set = f"fmi2Get{t}", f"fmi2Set{t}"
        self.vr = (fmi2ValueReference * self.n)(*vrs)
        self.buffer = (ctype * self.n)()
        self.view = np.ctypeslib.as_array(self.buffer).view(dtype)
        self.vr_address, self.address = ctypes.addressof(self.vr), ctypes.addressof(self.buffer)
        self.sent: bytes | None = None  # the values of the last set call


class Signals:
    """One unit's scalars by FMI name (``q[3]``, ``fallen``), in place in the batches' buffers.

    Real values read as float, Integer and Boolean as int.
    """

    def __init__(self, index: dict[str, tuple[np.ndarray, int]]) -> None:
        self.index = index
        self._vectors: dict[str, tuple[np.ndarray, int]] = {}

    def __getitem__(self, name: str):
        a, i = self.index[name]
        return a.item(i)

    def __setitem__(self, name: str, value) -> None:
        a, i = self.index[name]
        a[i] = value

    def update(self, values: dict[str, object]) -> None:
        """Write ``{FMI scalar name: value}`` into the buffers."""
        for name, value in values.items():
            self[name] = value

    def store(self, values: dict[str, object]) -> None:
        """Write encoded values (:mod:`.codec`, vectors whole).

        Names that are not signals (String variables) are left out.
        """
        for name, value in scalars(values).items():
            if name in self.index:
                self[name] = value

    def vec(self, name: str, n: int) -> np.ndarray:
        """Elements ``name[1..n]`` as a new float array (one slice: vectors are contiguous)."""
        at = self._vectors.get(name)
        if at is None:
            at = self._vectors[name] = self.index[f"{name}[1]"]
        a, i = at
        return a[i:i + n].astype(float)


def _index(ix: list[int]) -> slice | np.ndarray:
    """``ix`` as a slice when it is a run of consecutive indices (a view, not a gather)."""
    if ix == list(range(ix[0], ix[0] + len(ix))):
        return slice(ix[0], ix[0] + len(ix))
    return np.array(ix, dtype=np.intp)


class Exchange:
    """The signals between the units, in batches per unit and FMI type.

    Per unit and type one batch of outputs (read after the unit's step) and one of inputs
    (gathered from the others' outputs; a set call is skipped when its values, compared bit
    for bit, are those already set). The Planner's unconnected ``stopped`` input is set by
    the master (``extra``).

    A unit of :data:`~.interface.UNITS` missing from ``units`` runs in process: its
    outputs are written with :meth:`Signals.store` (its batches are never called).
    """

    def __init__(self, units: dict[str, FMUInstance]) -> None:
        self.units = units
        vr = {name: units[name].vr if name in units else
              {n: i for i, n in enumerate(n for v in variables for n in v.names)}
              for name, variables in UNITS.items()}
        self.outputs: dict[str, list[Batch]] = {}
        self.values: dict[str, Signals] = {}
        for name, variables in UNITS.items():
            by_type: dict[str, list[str]] = {}
            for v in variables:
                if v.causality == "output" and v.type != "String":
                    by_type.setdefault(v.type, []).extend(v.names)
            index: dict[str, tuple[np.ndarray, int]] = {}
            batches = []
            for t, names in by_type.items():
                b = Batch(t, [vr[name][n] for n in names])
                batches.append(b)
                index.update((n, (b.view, i)) for i, n in enumerate(names))
            self.outputs[name], self.values[name] = batches, Signals(index)
        wired: dict[str, dict[str, list[tuple[str, str, str]]]] = {}
        for src, out, dst, inp in connections():
            wired.setdefault(dst, {}).setdefault(var_type(dst, inp), []).append((src, out, inp))
        # dst -> [(batch, [(source view, source indices, batch indices)])]
        self.inputs: dict[str, list[tuple[Batch, list[tuple]]]] = {}
        self.extra: dict[str, dict[str, tuple[Batch, int]]] = {}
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
                b = Batch(t, [vr[dst][inp] for _, _, inp in items]
                           + [vr[dst][n] for n in extras])
                gathers = []
                for src in dict.fromkeys(s for s, _, _ in items):
                    at = [(k, self.values[src].index[out]) for k, (s, out, _) in
                          enumerate(items) if s == src]
                    view = at[0][1][0]
                    if any(a is not view for _, (a, _) in at):
                        raise TypeError(f"{src} -> {dst}: {t} inputs fed by outputs of "
                                        "another type")
                    gathers.append((view, _index([i for _, (_, i) in at]),
                                    _index([k for k, _ in at])))
                self.inputs.setdefault(dst, []).append((b, gathers))
                for j, n in enumerate(extras):
                    self.extra.setdefault(dst, {})[n] = (b, len(items) + j)

    def read(self, unit: str) -> Signals:
        """Get ``unit``'s outputs (one call per batch) and return its signals."""
        u = self.units[unit]
        for b in self.outputs[unit]:
            u.batch_call(b.get, b.vr_address, b.n, b.address)
        return self.values[unit]

    def feed(self, unit: str, extra: dict[str, object] | None = None) -> None:
        """Set ``unit``'s inputs from the other units' outputs and ``extra``.

        ``extra``: values of its unconnected inputs by name (the Planner's ``stopped``). A
        batch whose bytes equal those of its last successful set call is not set again.
        """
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
                u.batch_call(b.set, b.vr_address, b.n, b.address)
                b.sent = data
