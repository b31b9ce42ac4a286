"""Planner FMU (FMI 2.0 CS): simple model, fall indicator and support change (Fig. 5).

Thin pythonfmu adapter: variables in ``pushrec_cosim.cosim.interface.PLANNER``,
conventions in ``pushrec_cosim.cosim.adapter``. ``fmi2DoStep(t, h)`` runs the planner for
the plant's state at t; the command (new ``command_id``) is an output right after the call.
It plans at t_BR and, for successive support changes, one post-step time after touch-down.
"""

import pushrec_fmu_bootstrap  # noqa: F401, I001 - first: the bundled pushrec_cosim

import json

from pythonfmu.enums import Fmi2Status

from pushrec_cosim.cosim.adapter import Adapter, store
from pushrec_cosim.cosim.codec import encode_planner_output
from pushrec_cosim.cosim.interface import PLANNER, SOLES


class Planner(Adapter):
    VARS = PLANNER
    description = "pushrec-cosim planner: simple model, fall indicator, support change"
    author = "pushrec-cosim"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.unit = None
        self._n_plans = 0

    def initialize(self, run):
        from pushrec_cosim.model.vh import build_vh
        from pushrec_cosim.recovery.roles import PlannerUnit

        self.unit = PlannerUnit(run, build_vh())

    def do_step(self, current_time, step_size):
        if self.refuse_step():
            return False
        from pushrec_cosim.config.jsonable import jsonable

        v = self.values
        try:
            o = self.unit.step(current_time, v["q"].copy(), v["com"].copy(),
                               v["com_vel"].copy(), self.flag("contact"),
                               {s: float(v[f"{s}_fz"]) for s in SOLES},
                               frozenset(s for s, e in self.flag("established").items() if e),
                               bool(v["stopped"]))
        except Exception as exc:  # noqa: BLE001 - pythonfmu makes exceptions fatal
            return self.fail(f"planner: {type(exc).__name__}: {exc}")
        was_infeasible = v["infeasible"]
        store(v, encode_planner_output(o))
        if v["infeasible"] and not was_infeasible:  # the Integer output's words, once
            self.log(f"Planner: infeasible at t={current_time:.3f} s (infeasible_code "
                     f"{v['infeasible_code']}): {o.infeasible_reason}", Fmi2Status.warning)
        if len(self.unit.plans) != self._n_plans:
            self._n_plans = len(self.unit.plans)
            v["plans_json"] = json.dumps(jsonable(self.unit.plans), allow_nan=False)
        return True
