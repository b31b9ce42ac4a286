"""The leg's frontal tilt at touch-down is within the ankle's roll range: a sole lands flat
only if its ankle can roll it back by the leg's tilt (inversion away from the midline,
eversion towards it, a crossover)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from pushrec_cosim.errors import PlannerInfeasible
from pushrec_cosim.simple_model.api import plan
from pushrec_cosim.simple_model.support_change import ankle_roll_range_rad, default_limb
from pushrec_cosim.simple_model.timeline import TimelineConfig

CFG = TimelineConfig(max_support_changes=1)


def _tilt_deg(p, limb) -> float:
    """Signed frontal tilt of the planned leg at t_E, degrees (+: away from the midline)."""
    hip = np.asarray(p.landing_inputs["com_world"]) + np.asarray(limb.hip_offset_from_com_m)
    d = np.asarray(p.P) + np.array([0.0, 0.0, limb.ankle_height_m]) - hip
    side = math.copysign(1.0, limb.hip_offset_from_com_m[0])
    return math.degrees(math.atan2(side * d[0], -d[2]))


def test_the_vh_ankle_rolls_35_degrees_out_and_15_in():
    for foot in ("left_foot", "right_foot"):
        out, inward = ankle_roll_range_rad(foot)
        assert math.degrees(out) == pytest.approx(35.0)
        assert math.degrees(inward) == pytest.approx(15.0)
        assert default_limb(foot).leg_tilt_max_rad == (out, inward)


def test_a_crossover_beyond_the_eversion_range_is_refused():
    """Pushed right, the left foot's crossover in front tilts the leg inwards by more than
    15 degrees: without the bound it is planned, with it there is none."""
    com, vel = (0.02, 0.06, 0.86), (0.55, 0.0, 0.0)
    free = replace(default_limb("left_foot"), leg_tilt_max_rad=None)
    p = plan("env1", com, vel, config=CFG, limb=free)
    assert p.support_change and _tilt_deg(p, free) < -15.0
    with pytest.raises(PlannerInfeasible):
        plan("env1", com, vel, config=CFG, limb=default_limb("left_foot"))


def test_a_side_step_keeps_the_leg_within_the_bound():
    """A wide side step (22 degrees unbounded): bounded at 20 degrees the plan tilts the
    leg at most that much; at 10 degrees no P stabilises."""
    com, vel = (-0.02, 0.06, 0.86), (-0.7, 0.0, 0.0)
    free = replace(default_limb("left_foot"), leg_tilt_max_rad=None)
    unbounded = plan("env1", com, vel, config=CFG, limb=free)
    assert _tilt_deg(unbounded, free) > 21.0

    def bounded(out_deg):
        return replace(free, leg_tilt_max_rad=(math.radians(out_deg), math.radians(15.0)))

    p = plan("env1", com, vel, config=CFG, limb=bounded(20.0))
    assert p.support_change and _tilt_deg(p, bounded(20.0)) <= 20.0 + 1e-3
    with pytest.raises(PlannerInfeasible):
        plan("env1", com, vel, config=CFG, limb=bounded(10.0))
