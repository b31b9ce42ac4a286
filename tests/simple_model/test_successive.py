"""Successive support changes (paper Section II-B) and the CLI's negative numbers."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest
from helpers.paper import state_after_push

from pushrec_cosim.cli import main
from pushrec_cosim.errors import PlannerInfeasible
from pushrec_cosim.simple_model.api import plan
from pushrec_cosim.simple_model.support_change import default_limb
from pushrec_cosim.simple_model.timeline import TimelineConfig

TABLE4 = state_after_push(4)  # (environment, COM, COM velocity) after the push


def test_short_limb_fails_every_attempt_with_a_reason():
    """A leg too short to reach any surface: both attempts fail, the error says why."""
    limb = replace(default_limb(), reach_m=0.6)
    cfg = TimelineConfig(max_support_changes=2)
    with pytest.raises(PlannerInfeasible) as info:
        plan(*TABLE4, config=cfg, limb=limb)
    msg = str(info.value)
    assert info.value.reason == "no_feasible_P"
    assert "left_foot" in msg and "2 successive attempts" in msg
    assert "t_E = 0.300 s" in msg and "t_E = 0.500 s" in msg  # the two touch-downs tried
    assert "candidate regions" in msg


def test_one_attempt_when_successive_changes_are_off():
    limb = replace(default_limb(), reach_m=0.6)
    with pytest.raises(PlannerInfeasible, match="1 successive attempts"):
        plan(*TABLE4, config=TimelineConfig(max_support_changes=1), limb=limb)


@pytest.mark.parametrize("form", ["separate", "equals"])
def test_cli_accepts_negative_components(capsys, form):
    _, com_v, vel_v = state_after_push(5)  # Table V: negative x components
    assert com_v[0] < 0 and vel_v[0] < 0
    com, vel = (",".join(repr(c) for c in v) for v in (com_v, vel_v))
    args = (["--com", com, "--com-vel", vel] if form == "separate"
            else [f"--com={com}", f"--com-vel={vel}"])
    assert main(["plan", "--env", "env1", *args, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["support_change"] is True and out["P"][0] < -0.1  # Table V: steps left


def test_cli_still_rejects_a_non_number(capsys):
    with pytest.raises(SystemExit) as info:  # argparse usage error: one line, exit 2
        main(["plan", "--env", "env1", "--com", "-x,0,0.86", "--com-vel", "0,0.1,0"])
    assert info.value.code == 2 and capsys.readouterr().err.count("\n") == 1


def test_a_successive_change_succeeds_where_the_first_fails():
    """Table III with a shorter leg (reach 0.65 m): no stabilising P is reachable at
    t_E = 0.3 s, but one more step time brings the COM (and the hip) forward, and the second
    attempt lands on the slope at t_E = 0.5 s."""
    import numpy as np

    table3 = state_after_push(3)
    limb = replace(default_limb(), reach_m=0.65)
    with pytest.raises(PlannerInfeasible, match="1 successive attempts"):
        plan(*table3, config=TimelineConfig(max_support_changes=1), limb=limb)
    p = plan(*table3, config=TimelineConfig(max_support_changes=2), limb=limb)
    assert p.support_change and p.n_support_changes == 2
    assert p.t_E == pytest.approx(p.t_BR + 2 * 0.2)
    assert p.surface == "slope"
    n, o = np.array([0.0, -0.5, np.sqrt(3) / 2]), np.array([0.0, 0.5, 0.0])
    assert abs((np.asarray(p.P) - o) @ n) < 1e-6
    # the second P is further along the push than the default leg's first one
    assert p.P[1] > plan(*table3).P[1]
