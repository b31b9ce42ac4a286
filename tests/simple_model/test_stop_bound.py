"""The braking bound (simple_model/stop_bound.py) never rejects a candidate the NLP solves.

Every candidate NLP of a plan is solved with the bound's verdict recorded but ignored;
a candidate the NLP finds feasible must not be one the bound rejects, and on the wall
case the bound must reject some of the feet's candidates (else it saves nothing).
"""

from __future__ import annotations

import numpy as np
import pytest

from pushrec_cosim.errors import PlannerInfeasible
from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.simple_model import stop_bound
from pushrec_cosim.simple_model import support_change_nlp as nlp
from pushrec_cosim.simple_model.api import plan


def _verdicts(monkeypatch, env: str, com, vel, limb: str) -> list[tuple[str, bool, bool]]:
    """(limb, rejected by the bound, solved by the NLP) of every candidate of one plan."""
    calls: list[list] = []
    real_bound, real_solve = stop_bound.cannot_stop, nlp.solve_candidate

    def bound(*args):
        calls.append([args[1].name, real_bound(*args), None])
        return False  # the NLP runs whatever the verdict

    def solve(*args, **kwargs):
        out = real_solve(*args, **kwargs)
        calls[-1][2] = out is not None
        return out

    monkeypatch.setattr(nlp, "cannot_stop", bound)
    monkeypatch.setattr(nlp, "solve_candidate", solve)  # _search imports it per call
    try:
        plan(load_environment(env), com, vel, limb=limb)
    except PlannerInfeasible:
        pass
    return [tuple(c) for c in calls]


def test_wall_case_rejects_only_unsolvable_feet(monkeypatch):
    got = _verdicts(monkeypatch, "env3", (0.02, 0.06, 0.86), (0.9, 0.0, 0.0), "auto")
    assert len(got) == 15
    assert not any(rejected and solved for _, rejected, solved in got)
    feet = [g for g in got if g[0].endswith("_foot")]
    assert sum(rejected for _, rejected, _ in feet) >= 10
    assert all(solved for name, _, solved in got if name == "right_hand")


@pytest.mark.parametrize("case", ["table3", "table5"])
def test_paper_cases_not_rejected(monkeypatch, case):
    from pushrec_cosim.bench.planner import paper_cases

    _, env, com, vel, _ = next(c for c in paper_cases() if c[0] == case)
    got = _verdicts(monkeypatch, env, com, vel, "left_foot")
    assert got and all(solved and not rejected for _, rejected, solved in got)


@pytest.mark.slow
@pytest.mark.parametrize("speed", [0.5, 0.8, 1.1, 1.4])
@pytest.mark.parametrize("angle_deg", [0.0, 60.0, 150.0, 270.0])
def test_grid_of_pushes(monkeypatch, speed, angle_deg):
    a = np.radians(angle_deg)
    vel = (speed * np.cos(a), speed * np.sin(a), 0.0)
    for env in ("env1", "env3"):
        got = _verdicts(monkeypatch, env, (0.0, 0.05, 0.86), vel, "auto")
        assert not any(rejected and solved for _, rejected, solved in got), (env, got)
