"""The paper's cases (Tables III, IV, V) from the published COM states after Delta t.

Inputs and published P are the paper's, unchanged, read from the studies' ``[reference]``
(``studies/paper/table{3,4,5}.toml``, :mod:`helpers.paper`). The direction checks must hold; the
distance to the published P is printed (run with -s) and compared with 0.15 m. The limb's
hip offset and reach come from the VH (pushrec_cosim.model.vh: reach 0.798 m hip-to-ankle,
of which 0.08 m is the pelvis allowance; README shows how P moves with it).
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.paper import ROMAN, TABLES, published, state_after_push, tolerance

from pushrec_cosim.model import body_geometry as bg
from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.simple_model.api import plan

#: Table name -> table number (the study file's)
CASES = {ROMAN[t]: t for t in TABLES}
_PLANS: dict = {}


def _plan(name):
    if name not in _PLANS:
        _PLANS[name] = plan(*state_after_push(CASES[name]))
    return _PLANS[name]


@pytest.mark.parametrize("name", list(CASES))
def test_support_change_needed_with_the_left_foot(name):
    p = _plan(name)
    assert p.support_change and p.limb == "left_foot" and p.P is not None
    assert p.t_E == pytest.approx(p.t_BR + 0.2)


def test_table3_steps_onto_the_slope():
    p = _plan("III")
    assert p.surface == "slope" and p.P[1] > 0.5
    slope = load_environment("env2").patch("slope")
    assert abs(slope.signed_distance(p.P)) <= 1e-3


def test_table4_steps_behind_the_feet():
    p = _plan("IV")
    assert p.surface == "ground" and p.P[1] < -0.05 and abs(p.P[2]) <= 1e-3  # heel at -0.05


def test_table5_steps_left_and_forward():
    p = _plan("V")
    assert p.surface == "ground" and p.P[0] < -0.1 and p.P[1] > 0.0


@pytest.mark.parametrize("name", list(CASES))
def test_distance_to_published_P(name):
    p = _plan(name)
    paper_P = published(CASES[name], "P")
    dist = float(np.linalg.norm(p.P - paper_P))
    print(f"Table {name}: P = {np.round(p.P, 3).tolist()}, published "
          f"{paper_P.tolist()}, distance {dist:.3f} m")
    assert dist <= tolerance(CASES[name], "P")


@pytest.mark.parametrize("name", list(CASES))
def test_P_is_within_reach_of_the_hip_at_touch_down(name):
    """Independent check of the reach constraint on the returned plan (numpy, not CasADi)."""
    from pushrec_cosim.model.vh import build_vh

    env, *_ = state_after_push(CASES[name])
    p = _plan(name)
    x_e = p.com_world[np.argmin(np.abs(p.times_s - p.t_E))]
    limb = build_vh().limbs["left_foot"]
    normal = load_environment(env).patch(p.surface).normal_world
    ankle = p.P + bg.ANKLE_HEIGHT_M * normal
    assert np.linalg.norm(ankle - (x_e + limb.hip_offset_from_com_m)) <= limb.reach_m + 1e-6
