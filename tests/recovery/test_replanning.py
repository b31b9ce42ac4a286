"""Re-planning from the measured state: a "no step" decision is watched, a fall re-planned."""

import numpy as np
import pinocchio as pin
import pytest

from pushrec_cosim.model.pinocchio_model import load_pinocchio
from pushrec_cosim.model.posture import initial_configuration
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.recovery.roles import PlannerUnit
from pushrec_cosim.study import parse_study

SOLES = {"left_foot": True, "right_foot": True}
FZ = {"left_foot": 390.0, "right_foot": 390.0}


def _unit(**method):
    study = parse_study({"study": {"name": "r"}, "scenario": {
        "push": {"force": [0.0, 100.0, 0.0]}}, "method": {"limb": "auto", **method}})
    vh = build_vh()
    return PlannerUnit(study.runs()[0], vh), vh


def _state(vh):
    model, _ = load_pinocchio(vh)
    data = model.createData()
    q = initial_configuration(vh)
    pin.centerOfMass(model, data, q)
    return q, data.com[0].copy()


def test_a_quiet_state_is_watched_and_a_fall_later_gets_a_step():
    unit, vh = _unit()
    q, com = _state(vh)
    still = np.zeros(3)
    out = unit.step(0.1, q, com, still, SOLES, FZ, frozenset(SOLES), False)
    assert out.command is None and out.infeasible_reason is None  # t_BR: no step needed
    assert len(unit.plans) == 1 and unit.next_watch_s == pytest.approx(0.15)
    out = unit.step(0.15, q, com, still, SOLES, FZ, frozenset(SOLES), False)
    assert out.command is None and len(unit.plans) == 1  # watched: still no fall, no record
    falling = np.array([0.0, 0.9, 0.0])  # 0.9 m/s forward: beyond what the soles can stop
    out = unit.step(0.18, q, com, falling, SOLES, FZ, frozenset(SOLES), False)
    assert out.command is None  # between two watches nothing is checked
    out = unit.step(0.2, q, com, falling, SOLES, FZ, frozenset(SOLES), False)
    assert out.command is not None and out.command.lift_off_s == 0.2
    assert len(unit.plans) == 2 and unit.plans[1]["support_change"]


def test_no_watch_when_disabled_or_stopped():
    unit, vh = _unit(replan_period=0.0)
    q, com = _state(vh)
    unit.step(0.1, q, com, np.zeros(3), SOLES, FZ, frozenset(SOLES), False)
    out = unit.step(0.2, q, com, np.array([0.0, 0.9, 0.0]), SOLES, FZ, frozenset(SOLES), False)
    assert out.command is None and unit.next_watch_s is None
    unit, _ = _unit()
    unit.step(0.1, q, com, np.zeros(3), SOLES, FZ, frozenset(SOLES), False)
    out = unit.step(0.2, q, com, np.array([0.0, 0.9, 0.0]), SOLES, FZ, frozenset(SOLES), True)
    assert out.command is None  # a full stop ends the watch


def test_a_fixed_limb_not_in_contact_is_named_as_such():
    unit, vh = _unit(limb="left_foot")
    q, com = _state(vh)
    out = unit.step(0.1, q, com, np.array([0.0, 0.9, 0.0]),
                    {"left_foot": False, "right_foot": True}, FZ, frozenset({"right_foot"}),
                    False)
    assert out.infeasible_reason.startswith(
        "planner infeasible (limb_not_in_contact): left_foot not in contact at t=0.10 s")


def test_a_landing_is_watched_from_the_touch_down_on():
    """After a touch-down the fall indicator watches at once (every replan_period), so a
    landing the whole body cannot stop on gets its successive step before t_F."""
    unit, vh = _unit()
    q, com = _state(vh)
    falling = np.array([0.0, 0.9, 0.0])
    out = unit.step(0.1, q, com, falling, SOLES, FZ, frozenset(SOLES), False)
    limb = out.command.limb
    swing = {**SOLES, limb: False}
    others = frozenset(k for k in SOLES if k != limb)
    unit.step(0.2, q, com, falling, swing, FZ, others, False)  # released
    out = unit.step(0.3, q, com, falling, SOLES, FZ, frozenset(SOLES), False)  # landed
    assert out.landed and out.command_id == 1
    assert unit.next_watch_s == pytest.approx(0.35)
    assert unit.next_plan_s == pytest.approx(0.3 + unit.run.method.effective_post_step_time)
    out = unit.step(0.35, q, com, falling, SOLES, FZ, frozenset(SOLES), False)
    assert out.command_id == 2 and out.command.lift_off_s == 0.35  # long before t_F
    assert unit.plans[-1]["t_s"] == pytest.approx(0.35)


def test_a_successive_change_without_p_leaves_the_outcome_to_the_plant():
    """Only the plan at t_BR ends a run as infeasible: a later change that finds no P is
    recorded and the measured state watched again, the body braking meanwhile."""
    unit, vh = _unit()
    q, com = _state(vh)
    out = unit.step(0.1, q, com, np.array([0.0, 0.9, 0.0]), SOLES, FZ, frozenset(SOLES), False)
    limb = out.command.limb
    others = frozenset(k for k in SOLES if k != limb)
    unit.step(0.2, q, com, np.zeros(3), {**SOLES, limb: False}, FZ, others, False)
    unit.step(0.3, q, com, np.zeros(3), SOLES, FZ, frozenset(SOLES), False)  # landed
    hopeless = np.array([0.0, 6.0, 0.0])  # no step of a leg's length stops 6 m/s
    out = unit.step(0.35, q, com, hopeless, SOLES, FZ, frozenset(SOLES), False)
    assert unit.plans[-1]["t_s"] == pytest.approx(0.35)
    assert unit.plans[-1]["infeasible_reason"] is not None
    assert out.infeasible_reason is None and out.command_id == 1
    assert unit.next_watch_s == pytest.approx(0.4)
    assert unit.plans[-1]["limb"] == "auto"  # each foot's change was planned
    for t in (0.4, 0.45):  # up to max_failed_plans (3) plans without a P, then no more
        unit.step(t, q, com, hopeless, SOLES, FZ, frozenset(SOLES), False)
    assert len(unit.plans) == 4 and unit.n_failed == unit.run.method.max_failed_plans == 3
    assert unit.next_watch_s is None and unit.next_plan_s is None
    unit.step(0.5, q, com, hopeless, SOLES, FZ, frozenset(SOLES), False)
    assert len(unit.plans) == 4


def test_an_infeasible_plan_at_t_br_ends_the_run():
    unit, vh = _unit()
    q, com = _state(vh)
    out = unit.step(0.1, q, com, np.array([0.0, 6.0, 0.0]), SOLES, FZ, frozenset(SOLES), False)
    assert out.infeasible_reason is not None and out.command is None


def test_a_sole_that_flickers_out_of_contact_still_supports_the_plan():
    """A foot the controller held one period ago counts as a contact at t_BR, so that a
    light sole's contact flicker does not decide the plan (a side step with the other
    foot needs it as the stance)."""
    unit, vh = _unit()
    q, com = _state(vh)
    right_push = np.array([0.65, 0.0, 0.0])
    flicker = {"left_foot": False, "right_foot": True}
    out = unit.step(0.1, q, com, right_push, flicker, FZ, frozenset(SOLES), False)
    assert out.infeasible_reason is None and out.command.limb == "right_foot"
    unit, _ = _unit()
    out = unit.step(0.1, q, com, right_push, flicker, FZ, frozenset({"right_foot"}), False)
    assert out.command is None or out.command.limb != "right_foot"  # really lifted: no stance


def test_the_watch_waits_for_a_landed_limb_that_bounces():
    """A limb that bounces off its surface just after its touch-down is waited for: no
    change is planned for a support the body is about to regain (the hand on env3's wall
    bounced for 40 ms and was commanded again)."""
    unit, vh = _unit()
    q, com = _state(vh)
    falling = np.array([0.0, 0.9, 0.0])
    limb = unit.step(0.1, q, com, falling, SOLES, FZ, frozenset(SOLES), False).command.limb
    others = frozenset(k for k in SOLES if k != limb)
    unit.step(0.2, q, com, falling, {**SOLES, limb: False}, FZ, others, False)  # released
    unit.step(0.3, q, com, falling, SOLES, FZ, frozenset(SOLES), False)  # landed
    out = unit.step(0.35, q, com, falling, {**SOLES, limb: False}, FZ, others, False)
    assert out.command_id == 1 and len(unit.plans) == 1  # bouncing: no plan
    out = unit.step(0.36, q, com, falling, SOLES, FZ, frozenset(SOLES), False)
    assert out.command_id == 2 and unit.plans[-1]["t_s"] == pytest.approx(0.36)
