"""An adapter's signal values in one block that the FMU binary reads and writes directly.

The FMU binary (``fmus/fmi2_shim.c``) serves ``fmi2Get/Set{Real,Integer,Boolean}`` of an
adapter's inputs and outputs from a block of memory it allocated for the instance, without
entering Python (pythonfmu builds a Python list of value references and one Python object
per value for each call). :class:`SignalValues` is the adapter's ``values``: vectors are
numpy views of the block, scalars are read and written in it by name; other entries
(Strings) are plain. Outside the FMU binary (``pythonfmu build``, tests that construct an
adapter) the block is a numpy array of this process and nothing is shared.

A set call with a parameter, a String or a non-finite Real among its values goes to
pythonfmu as before (the adapter refuses and logs a non-finite input).
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np


class SignalValues(dict):
    """``{name: value}`` of one adapter; Real, Integer and Boolean signals in the block.

    A bound scalar reads as its type (float, int, bool) and is written in the block; a
    bound vector is a numpy view of the block (write it in place).
    """

    def __init__(self) -> None:
        super().__init__()
        self._scalars: dict[str, tuple[np.ndarray, int, Callable[[Any], Any]]] = {}

    def bind(self, name: str, array: np.ndarray, index: int, cast: Callable[[Any], Any]
             ) -> None:
        """Keep scalar ``name`` at ``array[index]``, read through ``cast``."""
        self._scalars[name] = (array, index, cast)
        dict.__setitem__(self, name, None)

    def __getitem__(self, name: str) -> Any:
        s = self._scalars.get(name)
        if s is None:
            return dict.__getitem__(self, name)
        a, i, cast = s
        return cast(a[i])

    def __setitem__(self, name: str, value: Any) -> None:
        s = self._scalars.get(name)
        if s is None:
            dict.__setitem__(self, name, value)
        else:
            s[0][s[1]] = value

    def store(self, encoded: dict[str, Any]) -> None:
        """Write :mod:`.codec` values (vectors in place)."""
        scalars = self._scalars
        for name, value in encoded.items():
            s = scalars.get(name)
            if s is not None:
                s[0][s[1]] = value
                continue
            current = dict.__getitem__(self, name)
            if isinstance(current, np.ndarray):
                current[:] = value
            else:
                dict.__setitem__(self, name, value)


class SignalBlock:
    """The block of ``n_real`` float64 and ``n_int`` int32 values of one instance.

    From the FMU binary when it is creating this instance (its ``pushrec_fast_alloc``),
    else a numpy array of this process (:attr:`shared` False).
    """

    def __init__(self, resources: str | None, n_real: int, n_int: int) -> None:
        self.lib = _binary(resources)
        base = self.lib.pushrec_fast_alloc(n_real, n_int) if self.lib is not None else None
        self.shared = bool(base)
        if base:
            self.real = np.ctypeslib.as_array((ctypes.c_double * max(n_real, 1))
                                              .from_address(base))[:n_real]
            self.ints = np.ctypeslib.as_array((ctypes.c_int * max(n_int, 1))
                                              .from_address(base + 8 * n_real))[:n_int]
        else:
            self.real, self.ints = np.zeros(n_real), np.zeros(n_int, dtype=np.intc)

    def map(self, real_slot: np.ndarray, int_slot: np.ndarray) -> bool:
        """Hand the binary each value reference's slot (-1 none, else index * 2 + is_input).

        True when the binary serves the signals' get and set calls from now on.
        """
        if not self.shared:
            return False
        r = np.ascontiguousarray(real_slot, dtype=np.intc)
        i = np.ascontiguousarray(int_slot, dtype=np.intc)
        ptr = ctypes.POINTER(ctypes.c_int)
        return self.lib.pushrec_fast_map(r.size, r.ctypes.data_as(ptr),
                                         i.ctypes.data_as(ptr)) == 0


def _binary(resources: str | None) -> Any:
    """The FMU binary beside ``resources`` (already loaded by the host), or None."""
    if not resources:
        return None
    folder = Path(resources).parent / "binaries" / "linux64"
    libs = [p for p in folder.glob("*.so") if not p.name.endswith("_pythonfmu.so")]
    if len(libs) != 1:
        return None
    try:
        lib = ctypes.CDLL(str(libs[0]))
        alloc, fmap = lib.pushrec_fast_alloc, lib.pushrec_fast_map
    except (OSError, AttributeError):  # not our binary (or an older one): no shared block
        return None
    alloc.restype, alloc.argtypes = ctypes.c_void_p, [ctypes.c_size_t, ctypes.c_size_t]
    fmap.restype = ctypes.c_int
    fmap.argtypes = [ctypes.c_size_t, ctypes.POINTER(ctypes.c_int), ctypes.POINTER(ctypes.c_int)]
    return lib
