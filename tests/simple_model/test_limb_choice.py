"""method.limb = "auto": a contact change of each foot is planned, the largest static
margin wins, and the record says which limb, why and the runner-up."""

from __future__ import annotations

import numpy as np
import pytest

from pushrec_cosim.errors import PlannerInfeasible
from pushrec_cosim.simple_model.api import plan
from pushrec_cosim.simple_model.limb_choice import (
    CRITERION,
    LimbCandidate,
    choose_limb,
    static_margin_m,
)

COM = (0.0, 0.05, 0.86)


@pytest.mark.parametrize(("vx", "limb"), [(0.6, "right_foot"), (-0.6, "left_foot")])
def test_a_lateral_push_steps_with_the_foot_on_its_side(vx, limb):
    p = plan("env1", COM, (vx, 0.1, 0.0), limb="auto")
    assert p.limb == limb
    choice = p.limb_choice
    assert choice["criterion"] == CRITERION and choice["chosen"] == limb
    margins = {c["limb"]: c["margin_m"] for c in choice["candidates"]}
    assert margins[limb] == max(margins.values())
    assert choice["runner_up"] == next(k for k in margins if k != limb)
    assert static_margin_m(p) == pytest.approx(margins[limb], abs=1e-6)


def test_the_choice_is_mirror_symmetric():
    right = plan("env1", COM, (0.6, 0.1, 0.0), limb="auto")
    left = plan("env1", COM, (-0.6, 0.1, 0.0), limb="auto")
    assert right.P[0] == pytest.approx(-left.P[0], abs=1e-6)
    assert right.P[1:] == pytest.approx(left.P[1:], abs=1e-6)


def test_margin_is_the_distance_inside_the_region_after_the_step():
    p = plan("env1", COM, (0.0, 0.6, 0.0), limb="left_foot")
    m = static_margin_m(p)
    assert m is not None and m > 0
    # shifting the final COM by the margin towards the nearest edge puts it on the edge
    verts = np.asarray(p.region_after.vertices)
    x = np.asarray(p.com_world)[-1, :2]
    d = min(_point_segment(x, verts[i], verts[(i + 1) % len(verts)])
            for i in range(len(verts)))
    assert d == pytest.approx(m, abs=1e-9)


def _point_segment(x, a, b):
    t = np.clip(np.dot(x - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    return float(np.linalg.norm(x - (a + t * (b - a))))


def test_no_stabilising_limb_names_every_reason():
    def nothing(limb):
        return LimbCandidate(limb, None, f"{limb} cannot")

    chosen, record = choose_limb(["left_foot", "right_foot"], nothing)
    assert chosen.plan is None and "left_foot: left_foot cannot" in chosen.reason
    assert "right_foot: right_foot cannot" in chosen.reason
    assert record["chosen"] is None and record["runner_up"] is None


def test_a_stable_state_plans_once():
    calls = []

    def stable(limb):
        calls.append(limb)
        return LimbCandidate(limb, plan("env1", COM, (0.0, 0.05, 0.0)))

    chosen, record = choose_limb(["left_foot", "right_foot"], stable)
    assert calls == ["left_foot"] and not chosen.plan.support_change
    assert record["chosen"] == "left_foot"


def test_an_infeasible_limb_leaves_the_other():
    real = plan("env1", COM, (0.6, 0.1, 0.0), limb="right_foot")

    def one(limb):
        return LimbCandidate(limb, real) if limb == "right_foot" else \
            LimbCandidate(limb, None, "no P")

    chosen, record = choose_limb(["left_foot", "right_foot"], one)
    assert chosen.limb == "right_foot" and record["runner_up"] is None


def test_auto_infeasible_raises_planner_infeasible():
    with pytest.raises(PlannerInfeasible, match="no limb"):
        plan("env1", COM, (0.0, 6.0, 0.0), limb="auto")
