"""Planner FMU (FMI 2.0 CS): simple model, fall indicator and support change (Fig. 5).

Thin pythonfmu adapter: variables in ``pushrec_cosim.cosim.interface.PLANNER``,
conventions in ``pushrec_cosim.cosim.adapter``. ``fmi2DoStep(t, h)`` runs the planner for
the plant's state at t; the command (new ``command_id``) is an output right after the call.
It plans at t_BR and, for successive support changes, one post-step time after touch-down.
"""

import json
import sys
from pathlib import Path

_RESOURCES = str(Path(__file__).resolve().parent)
if _RESOURCES not in sys.path:  # the bundled pushrec_cosim first
    sys.path.insert(0, _RESOURCES)

from pushrec_cosim.cosim.adapter import Adapter  # noqa: E402
from pushrec_cosim.cosim.interface import PLANNER, SOLES, limb_index  # noqa: E402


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
        from pushrec_cosim.study.outcome import jsonable

        v = self.values
        try:
            o = self.unit.step(current_time, v["q"].copy(), v["com"].copy(),
                               v["com_vel"].copy(), self.flag("contact"),
                               {s: float(v[f"{s}_fz"]) for s in SOLES},
                               frozenset(s for s, e in self.flag("established").items() if e),
                               bool(v["stopped"]))
        except Exception as exc:  # noqa: BLE001 - pythonfmu makes exceptions fatal
            return self.fail(f"planner: {type(exc).__name__}: {exc}")
        c = o.command
        v["command_id"] = o.command_id
        if c is not None:
            v["command_limb"] = limb_index(c.limb)
            v["command_P"][:] = c.target_position_world
            v["command_normal"][:] = c.target_normal_world
            v["command_lift_off"], v["command_step_time"] = c.lift_off_s, c.step_time_s
            v["command_mu"] = c.mu
        v["infeasible"] = o.infeasible_reason is not None
        v["infeasible_reason"] = o.infeasible_reason or ""
        v["swing_limb"], v["landed"] = limb_index(o.swing_limb), bool(o.landed)
        v["has_touchdown"] = o.touchdown_position is not None
        if o.touchdown_position is not None:
            v["touchdown_position"][:] = o.touchdown_position
        v["offline_time"] = float(o.offline_time_s)
        if len(self.unit.plans) != self._n_plans:
            self._n_plans = len(self.unit.plans)
            v["plans_json"] = json.dumps(jsonable(self.unit.plans), allow_nan=False)
        return True
