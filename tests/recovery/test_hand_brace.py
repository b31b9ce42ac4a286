"""Acceptance of issue 18: a push towards env3's wall that no foot step survives is
recovered by a right-hand contact addition on the wall."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from pushrec_cosim.plant.pybullet_plant import LINK_FRICTION
from pushrec_cosim.recovery import columns as C
from pushrec_cosim.recovery import run_recovery
from pushrec_cosim.study import load_study, parse_study

STUDY = Path(__file__).parents[2] / "studies/hands/wall_push.toml"


def _run(magnitude_N: float | None = None, limb: str | None = None):
    """The study's base run (env3, a thorax push to the right), with another push size or
    a stated limb."""
    if magnitude_N is None and limb is None:
        return load_study(STUDY).base_run()
    data = tomllib.loads(STUDY.read_text())
    data.pop("design", None)
    if magnitude_N is not None:
        data["scenario"]["push"]["magnitude"] = magnitude_N
    if limb is not None:
        data["method"]["limb"] = limb
    return parse_study(data, file=str(STUDY), study_dir=STUDY.parent).runs()[0]


def _assert_braced_by_the_right_hand(run, res) -> None:
    s, frame = res.summary, res.timeseries
    assert s["recovered"] and s["limb"] == "right_hand" and s["time_to_stop_s"] is not None
    t = frame["t [s]"].to_numpy()
    on = frame[C.contact("right_hand")].to_numpy() > 0.5
    down = int(np.argmax(on & (t > s["t_BR"])))
    assert on[down:].all()                                  # the hand stays on the wall
    f = frame[C.wrench("right_hand")[:3]].to_numpy()[down:]
    n = np.array([-1.0, 0.0, 0.0])                          # the wall's normal
    fn = f @ n
    assert fn.min() > 0.0
    tangential = np.linalg.norm(f - fn[:, None] * n, axis=1)
    # inside the plant's friction cone (the wall's mu; Coulomb's law, PyBullet's clamp at
    # equality up to rounding): the controller's pyramid (that mu times the friction
    # fraction) bounds the force it plans, not the one the plant measures. Until session
    # 10 the plant's cone was half the wall's mu (the links' friction 0.5 instead of 1.0).
    mu = run.environment().patch("wall.front").mu * LINK_FRICTION
    assert np.all(tangential <= mu * fn * (1.0 + 1e-9))


@pytest.mark.slow
def test_a_push_the_feet_do_not_survive_is_recovered_with_the_right_hand():
    # 40 N s: either foot's planned step falls in the closed loop (the right foot's arm
    # meets the wall, the left foot's crossover falls), the automatic choice takes the hand
    # (at 35 N s the left foot's crossover recovers since session 7's contact hold)
    for foot in ("right_foot", "left_foot"):
        assert not run_recovery(_run(400.0, foot)).summary["recovered"]
    run = _run(400.0)
    _assert_braced_by_the_right_hand(run, run_recovery(run))


@pytest.mark.slow
def test_the_50_Ns_push_no_foot_plan_survives_is_recovered_with_the_right_hand():
    # the palm touches at 0.24 s at 0.75 m/s (5 m/s before the approach damper,
    # wbc/approach.py, which bounced it off the wall for a sample); with the muscles'
    # force-velocity relation the head met the wall at 0.36 s before the brace clearance
    # (wbc/brace_clearance.py) kept it off (docs/controller.md, Session 10)
    run = _run()       # env3, 50 N s to the right at the thorax
    res = run_recovery(run)
    feet = [c for c in res.plans[0]["limb_choice"]["candidates"]
            if c["limb"].endswith("foot")]
    assert feet and not any(c["feasible"] for c in feet)   # no foot step survives it
    _assert_braced_by_the_right_hand(run, res)
