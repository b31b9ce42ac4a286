"""The outcome classes: every end reason the masters write has its class."""

from pushrec_cosim.config.outcomes import ALL_OUTCOMES, FAILED, OUTCOMES, outcome_of


def test_each_reason_prefix_gives_its_outcome():
    assert outcome_of(True, None) == "recovered"
    assert outcome_of(False, "fall at t=0.52 s: pelvis below 0.6 m") == "fell"
    assert outcome_of(False, "no full stop within 3.0 s (COM speed 0.1 m/s)") == "not_stopped"
    assert outcome_of(False, "plant diverged: plant state diverged at t=1 s") == "diverged"
    assert outcome_of(False, "planner infeasible (no_P): none") == "infeasible"
    assert outcome_of(False, "controller QP failed: t=0.2 s") == "controller_failed"


def test_an_unknown_reason_is_a_tool_failure_not_a_fall():
    assert outcome_of(False, "libcosim step failed at t=0.1 s: x") == FAILED
    assert outcome_of(False, None) == FAILED
    assert ALL_OUTCOMES == (*OUTCOMES, FAILED)
