"""The common part of the three pythonfmu adapters (``fmus/*/pushrec_*_fmu.py``).

:class:`Adapter` registers the variables of one unit (:mod:`.interface`) on a pythonfmu
``Fmi2Slave``, keeps their values in numpy arrays, checks inputs and resolves the run from
the parameters (:mod:`.params`). The adapters only build their unit in
``exit_initialization_mode`` and call it in ``do_step``.

Calling convention (all three FMUs): ``fmi2DoStep(t, h)`` computes the unit for the
communication point ``t`` and makes its outputs available right after the call: the
planner's command and the controller's torques *for time t* (they take no time), the
plant's state *at t + h* (it integrates [t, t + h] with the torques set before the call).
A master reads the planner's and the controller's outputs after their doStep at t.

Errors. pythonfmu (0.6) turns a Python exception into fmi2Fatal *and frees the Python
instance*, and a ``do_step`` returning False into fmi2Discard, which the FMUs' binary
(``fmus/fmi2_shim.c``) turns into fmi2Error. So the adapters never raise: a non-finite
Real input (or parameter) is refused with a log message of status fmi2Error naming the
variable (fmi2SetReal itself returns OK), and the next fmi2DoStep returns fmi2Error; bad
parameters are logged (Error) in fmi2ExitInitializationMode and every fmi2DoStep is then
refused; a unit that fails in a step logs the reason with status Error (``controller QP
failed: ...``, ``plant diverged: ...``, the in-process loop's words) and returns
fmi2Error. The master (:mod:`.master`) treats a call that logged an Error as failed,
whatever it returned.

The FMUs do not declare
canGetAndSetFMUstate: pythonfmu's state saves only registered variables, not the units'
internal state (simulator, QP warm start, planner timeline).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from typing import Any

import numpy as np
from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status

from pushrec_cosim.cosim.interface import Var
from pushrec_cosim.cosim.params import get_key, with_overrides
from pushrec_cosim.cosim.signal_block import SignalBlock, SignalValues

_TYPES = {"Real": Real, "Integer": Integer, "Boolean": Boolean, "String": String}
_CAST = {"Real": float, "Integer": int, "Boolean": bool, "String": str}


def store(values: dict[str, Any], encoded: dict[str, Any]) -> None:
    """Write :mod:`.codec` values into an adapter's ``values`` (vectors in place)."""
    if isinstance(values, SignalValues):
        values.store(encoded)
        return
    for name, value in encoded.items():
        if isinstance(values[name], np.ndarray):
            values[name][:] = value
        else:
            values[name] = value


def use_bundle(resources: str | None) -> None:
    """Import ``pushrec_cosim`` modules not yet imported from this FMU's own bundle.

    A Python host that loads FMUs one after another (``fmpy.simulate_fmu`` extracts each
    into a temporary folder and deletes it afterwards) keeps the package imported by the
    first one, whose files may be gone: an imported package whose folders are all gone
    gets this FMU's copy on its ``__path__`` (a package with its files, e.g. the host's
    own, is left alone).
    """
    import sys
    from pathlib import Path

    if not resources:
        return
    root = Path(resources)
    top = sys.modules.get("pushrec_cosim")
    if top is None or all(Path(p).is_dir() for p in getattr(top, "__path__", ())):
        return  # the package's own folders are there: so are its sub-packages'
    for name, module in list(sys.modules.items()):
        path = getattr(module, "__path__", None)
        if not (name == "pushrec_cosim" or name.startswith("pushrec_cosim.")) or path is None:
            continue
        folder = root.joinpath(*name.split("."))
        if folder.is_dir() and not any(Path(p).is_dir() for p in path):
            path.insert(0, str(folder))


class Adapter(Fmi2Slave):
    """Variables of :attr:`VARS` on a pythonfmu slave; see the module docstring."""

    VARS: tuple[Var, ...] = ()
    DEFAULT_RUN_FILE = "default_run.json"
    DEFAULT_INPUTS_FILE = "default_inputs.json"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        use_bundle(self.resources)
        self.run_json = self._default_run_json()
        self._run_dict = json.loads(self.run_json) if self.run_json else None
        self.overrides: dict[str, Any] = {}
        self.bad_input: str | None = None  # why the next do_step must fail
        self.values = SignalValues()
        self.settings: dict[str, Any] = {}  # parameters without a run key
        signals = [v for v in self.VARS if v.causality != "parameter" and v.type != "String"]
        self._block = SignalBlock(self.resources,
                                  sum(max(v.size, 1) for v in signals if v.type == "Real"),
                                  sum(max(v.size, 1) for v in signals if v.type != "Real"))
        self._offsets: dict[str, int] = {}
        self._flag_names: dict[str, list[tuple[str, str]]] = {}
        for var in self.VARS:
            if var.causality == "parameter":
                self._register_parameter(var)
            else:
                self._register_signal(var)
        store(self.values, self._default_inputs())
        self._map_block()

    # ------------------------------------------------------------- registration
    def _register_parameter(self, var: Var) -> None:
        cls, cast = _TYPES[var.type], _CAST[var.type]
        kw = {"causality": Fmi2Causality.parameter, "variability": Fmi2Variability.fixed,
              "description": var.description}
        if var.name == "run_json":
            self.register_variable(String("run_json", getter=lambda: self.run_json,
                                          setter=self._set_run_json, **kw))
            return
        if var.key is None:  # a setting of the FMU, not of the run (e.g. plant_engine)
            self.settings[var.name] = var.default
            self.register_variable(cls(
                var.name, getter=lambda n=var.name: self.settings[n],
                setter=lambda x, n=var.name: self.settings.__setitem__(n, cast(x)), **kw))
            return
        for i, name in enumerate(var.names):
            idx = i if var.size else None
            self.register_variable(cls(
                name, getter=lambda v=var, j=idx: cast(self._param(v, j)),
                setter=lambda x, v=var, j=idx: self._set_param(v, j, x), **kw))

    def _register_signal(self, var: Var) -> None:
        cls, cast = _TYPES[var.type], _CAST[var.type]
        causality = {"input": Fmi2Causality.input, "output": Fmi2Causality.output,
                     "local": Fmi2Causality.local}[var.causality]
        variability = (Fmi2Variability.continuous if var.type == "Real"
                       else Fmi2Variability.discrete)
        if var.type == "String":
            self.values[var.name] = ""
        else:
            block = self._block.real if var.type == "Real" else self._block.ints
            kind = "Real" if var.type == "Real" else "Int"
            k = self._offsets.get(kind, 0)
            self._offsets[kind] = k + max(var.size, 1)
            self._offsets[var.name] = k
            if var.size:
                self.values[var.name] = block[k:k + var.size]
            else:
                self.values.bind(var.name, block, k, cast)
        for i, name in enumerate(var.names):
            idx = i if var.size else None
            getter: Callable[..., Any]  # called with no arguments (defaults bind v, j)
            if var.size:
                getter = lambda v=var.name, j=idx: cast(self.values[v][j])  # noqa: E731
            else:
                getter = lambda v=var.name: cast(self.values[v])  # noqa: E731
            setter = None
            if var.causality == "input":
                setter = lambda x, v=var, j=idx: self._set_input(v, j, x)  # noqa: E731
            self.register_variable(cls(name, causality=causality, variability=variability,
                                       description=var.description, getter=getter,
                                       setter=setter))

    def _map_block(self) -> None:
        """Tell the FMU binary where each signal's value is (:mod:`.signal_block`)."""
        n_vr = max(self.vars, default=-1) + 1
        real_slot = np.full(n_vr, -1, dtype=np.intc)
        int_slot = np.full(n_vr, -1, dtype=np.intc)
        by_name = {n: (v, i) for v in self.VARS
                   if v.causality != "parameter" and v.type != "String"
                   for i, n in enumerate(v.names)}
        for vr, sv in self.vars.items():
            if sv.name in by_name:
                var, i = by_name[sv.name]
                slots = real_slot if var.type == "Real" else int_slot
                slots[vr] = 2 * (self._offsets[var.name] + i) + (var.causality == "input")
        self.block_shared = self._block.map(real_slot, int_slot)

    # --------------------------------------------------------------- parameters
    def _default_run_json(self) -> str:
        from pathlib import Path

        if self.resources is None:
            return ""
        p = Path(self.resources) / self.DEFAULT_RUN_FILE
        return p.read_text() if p.is_file() else ""

    def _default_inputs(self) -> dict[str, Any]:
        """The inputs' start values (``resources/default_inputs.json``; none: zeros)."""
        from pathlib import Path

        if self.resources is None:
            return {}
        p = Path(self.resources) / self.DEFAULT_INPUTS_FILE
        return json.loads(p.read_text()) if p.is_file() else {}

    def _set_run_json(self, text: str) -> None:
        self.run_json = str(text)
        self._run_dict = json.loads(self.run_json)

    def _param(self, var: Var, i: int | None) -> Any:
        assert var.key is not None  # only run parameters are registered with _param
        value = self.overrides.get(var.key)
        if value is None:
            if self._run_dict is None:
                return {"Real": 0.0, "Integer": 0, "Boolean": False, "String": ""}[var.type]
            value = get_key(self._run_dict, var.key)
        return value if i is None else value[i]

    def _set_param(self, var: Var, i: int | None, x: Any) -> None:
        assert var.key is not None  # only run parameters are registered with _set_param
        if var.type == "Real" and not math.isfinite(float(x)):
            self.bad_input = self._refuse(var, i, x)
            return
        if i is None:
            self.overrides[var.key] = _CAST[var.type](x)
        else:
            current = list(self._param(var, None))
            current[i] = float(x)
            self.overrides[var.key] = current

    def exit_initialization_mode(self) -> None:
        """fmi2ExitInitializationMode: resolve the run and build the unit (:meth:`initialize`).

        Bad parameters are logged with status Error, not raised (pythonfmu would make the
        instance fatal); every later do_step is then refused (:meth:`refuse_step`).
        """
        try:
            self.initialize(self.resolved_run())
        except Exception as exc:  # noqa: BLE001 - pythonfmu would make any exception fatal
            self.bad_input = f"{self.modelName}: bad parameters: {' '.join(str(exc).split())}"
            self.log(self.bad_input, Fmi2Status.error)

    def initialize(self, run) -> None:
        """Build the unit for ``run`` (a :class:`ResolvedRun`); see the adapters."""
        raise NotImplementedError

    def resolved_run(self):
        """The run of the parameters: ``run_json`` with the overrides applied."""
        from pushrec_cosim.config.run import ResolvedRun

        if not self.run_json:
            raise ValueError("parameter run_json is not set (give a ResolvedRun JSON)")
        return with_overrides(ResolvedRun.from_json(self.run_json), self.overrides)

    # ------------------------------------------------ fast paths for Real signals
    def _real_slots(self) -> dict[int, tuple[Any, Any, Var, int | None]]:
        """Vr -> (array or None, index or name, Var, element) of Real inputs/outputs."""
        slots = getattr(self, "_slots", None)
        if slots is None:
            slots = {}
            by_name = {n: (v, i if v.size else None) for v in self.VARS
                       if v.type == "Real" and v.causality != "parameter"
                       for i, n in enumerate(v.names)}
            for vr, sv in self.vars.items():
                if sv.name in by_name:
                    var, i = by_name[sv.name]
                    slots[vr] = (self.values[var.name] if var.size else None, i, var, i)
            self._slots = slots
        return slots

    def _plan(self, vrs, setting: bool) -> list[tuple[Any, Any, Any]]:
        """A get/set call on Real signals as segments, cached by its value references.

        ``(array, start, stop)`` for a run of one vector's elements (inputs only when
        setting), ``(None, vr, None)`` for any other variable (element by element).
        """
        key = (setting, tuple(vrs))
        plans = self.__dict__.setdefault("_plans", {})
        plan = plans.get(key)
        if plan is None:
            slots, plan = self._real_slots(), []
            for vr in vrs:
                slot = slots.get(vr)
                if slot is None or slot[0] is None or (setting and slot[2].causality != "input"):
                    plan.append((None, vr, None))
                elif plan and plan[-1][0] is slot[0] and plan[-1][2] == slot[1]:
                    plan[-1] = (slot[0], plan[-1][1], slot[1] + 1)
                else:
                    plan.append((slot[0], slot[1], slot[1] + 1))
            if len(plans) < 256:  # a master repeats a few calls; others are not cached
                plans[key] = plan
        return plan

    def get_real(self, vrs):
        """fmi2GetReal: the values of ``vrs``, a vector's run of elements as one slice."""
        out: list[float] = []
        for a, i0, i1 in self._plan(vrs, False):
            if a is not None:
                out += a[i0:i1].tolist()
            else:
                out.append(self._get_real_one(i0))
        return out

    def _get_real_one(self, vr) -> float:
        slot = self._real_slots().get(vr)
        if slot is None:
            return super().get_real([vr])[0]
        if slot[0] is not None:
            return float(slot[0][slot[1]])
        return float(self.values[slot[2].name])

    def set_real(self, vrs, values):
        """fmi2SetReal: store ``values`` at ``vrs``; a non-finite input is refused (logged).

        Runs of a vector input's elements are stored as one slice; with a NaN or an inf
        among the values every element goes through the checked one-by-one path.
        """
        if len(vrs) != len(values):
            raise ValueError(f"set_real: {len(vrs)} value references, {len(values)} values")
        if not math.isfinite(sum(values)):  # a NaN or an inf: element by element, refused
            for vr, x in zip(vrs, values, strict=True):
                self._set_real_one(vr, x)
            return
        k = 0
        for a, i0, i1 in self._plan(vrs, True):
            if a is not None:
                a[i0:i1] = values[k:k + i1 - i0]
                k += i1 - i0
            else:
                self._set_real_one(i0, values[k])
                k += 1

    def _set_real_one(self, vr, x) -> None:
        slot = self._real_slots().get(vr)
        if slot is None or slot[2].causality != "input":
            super().set_real([vr], [x])
            return
        x = float(x)
        if not math.isfinite(x):
            self.bad_input = self._refuse(slot[2], slot[3], x)
        elif slot[0] is not None:
            slot[0][slot[1]] = x
        else:
            self.values[slot[2].name] = x

    # ------------------------------------------------------------------- inputs
    def _set_input(self, var: Var, i: int | None, x: Any) -> None:
        if var.type == "Real":
            x = float(x)
            if not math.isfinite(x):
                self.bad_input = self._refuse(var, i, x)
                return
        else:
            x = _CAST[var.type](x)
        if i is None:
            self.values[var.name] = x
        else:
            self.values[var.name][i] = x

    def _refuse(self, var: Var, i: int | None, x: Any) -> str:
        name = var.name if i is None else f"{var.name}[{i + 1}]"
        msg = (f"{self.modelName}: input {name} = {x!r} is not finite; the value is refused "
               "and the next doStep fails")
        self.log(msg, Fmi2Status.error)
        return msg

    # ------------------------------------------------------------------ helpers
    def flag(self, prefix_suffix: str) -> dict[str, bool]:
        """``{sole: value}`` of the Boolean per-sole variables ``<sole>_<suffix>``."""
        names = self._flag_names.get(prefix_suffix)
        if names is None:
            from pushrec_cosim.cosim.interface import SOLES

            names = self._flag_names[prefix_suffix] = [(s, f"{s}_{prefix_suffix}")
                                                       for s in SOLES]
        v = self.values
        return {s: bool(v[n]) for s, n in names}

    def refuse_step(self) -> bool:
        """True (after logging why) when a refused input forbids this step."""
        if self.bad_input is None:
            return False
        self.log(f"{self.bad_input}: doStep refused", Fmi2Status.error)
        return True

    def fail(self, message: str) -> bool:
        """Log ``message`` with status Error; the value a failed do_step returns."""
        self.log(message, Fmi2Status.error)
        return False
