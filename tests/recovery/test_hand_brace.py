"""Acceptance of issue 18: a push towards env3's wall that no foot step survives is
recovered by a right-hand contact addition on the wall."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pushrec_cosim.recovery import columns as C
from pushrec_cosim.recovery import run_recovery
from pushrec_cosim.study import load_study

STUDY = Path(__file__).parents[2] / "studies/hands/wall_push.toml"


@pytest.mark.slow
def test_a_push_at_the_wall_is_recovered_with_the_right_hand():
    run = load_study(STUDY).base_run()       # env3, 50 N s to the right at the thorax
    res = run_recovery(run)
    s, frame = res.summary, res.timeseries
    first = res.plans[0]
    feet = [c for c in first["limb_choice"]["candidates"] if c["limb"].endswith("foot")]
    assert feet and not any(c["feasible"] for c in feet)   # no foot step survives it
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
    # inside the controller's friction pyramid (the wall's mu times the friction fraction)
    mu = run.environment().patch("wall.front").mu * run.method.controller.friction_fraction
    assert np.all(tangential <= mu * fn)
