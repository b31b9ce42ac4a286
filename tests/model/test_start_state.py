"""The VH's start state in an environment: supports under both soles, nothing in its volume.

Each refusal is also in the malformed study corpus (tests/study/malformed/env_*.toml).
"""

from __future__ import annotations

import numpy as np
import pytest

from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.model import body_geometry as bg
from pushrec_cosim.model.environment import ENVIRONMENTS_DIR, load_environment, parse_environment
from pushrec_cosim.model.start_state import (
    START_ANKLES_WORLD,
    check_start_state,
    start_sole_corners,
    start_volume,
)
from pushrec_cosim.model.vh import build_vh

GROUND = {"name": "ground", "type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1],
          "mu": 0.8}


def env_of(*surfaces):
    return parse_environment({"environment": {"name": "t"}, "surface": list(surfaces)},
                             file="t.toml")


@pytest.mark.parametrize("path", sorted(ENVIRONMENTS_DIR.glob("*.toml")), ids=lambda p: p.stem)
def test_every_shipped_environment_is_a_valid_start(path):
    start = check_start_state(load_environment(path))
    assert start.mu == 0.8 and set(start.supports) == {"left_foot", "right_foot"}


def test_start_soles_and_volume_come_from_the_model():
    left = start_sole_corners(START_ANKLES_WORLD["left_foot"])
    np.testing.assert_allclose(left.min(axis=0), [-0.1 - bg.SOLE_HALF_WIDTH_M, -bg.SOLE_HEEL_M, 0])
    np.testing.assert_allclose(left.max(axis=0), [-0.1 + bg.SOLE_HALF_WIDTH_M, bg.SOLE_TOE_M, 0])
    lo, hi = start_volume()
    assert lo[2] == 0.0 and hi[2] == pytest.approx(build_vh().stature_m)
    assert hi[1] == pytest.approx(bg.SOLE_TOE_M)  # the toes are the front of the VH
    assert hi[0] > 0.1 + bg.SOLE_HALF_WIDTH_M  # the arms hang outside the feet
    assert lo[0] == pytest.approx(-hi[0]) and lo[1] < -bg.SOLE_HEEL_M  # the trunk's back


def test_a_box_top_is_a_start_surface():
    platform = {"name": "platform", "type": "box", "center": [0, 0.2, -0.25],
                "size": [1.0, 1.0, 0.5], "mu": 0.6}
    start = check_start_state(env_of(platform))
    assert start.supports == {"left_foot": "platform.top", "right_foot": "platform.top"}
    assert start.mu == 0.6


def test_the_start_mu_is_the_least_under_the_two_soles():
    ice = {"name": "ice", "type": "box", "center": [0.5, 0.0, -0.1], "size": [0.9, 1.0, 0.2],
           "mu": 0.1}  # under the right sole only (x from 0.05 to 0.95)
    ground = dict(GROUND, point=[0, 0, -0.2])  # the floor under the ice, 0.2 m lower
    left = {"name": "mat", "type": "box", "center": [-0.5, 0.0, -0.1], "size": [0.9, 1.0, 0.2],
            "mu": 0.9}
    env = env_of(ground, ice, left)
    assert check_start_state(env).mu == 0.1
    assert env.start_surface_mu() == 0.1


@pytest.mark.parametrize("surfaces, key, text", [
    ([dict(GROUND, point=[0, 0, 0.3])], "surface[0].point", "0.300 m above"),
    ([dict(GROUND, point=[0, 0, -0.3])], "surface[0].point", "0.300 m below"),
    ([dict(GROUND, normal=[0, 0, -1])], "surface[0].normal", "does not face up"),
    ([dict(GROUND, mu=0.0)], "surface[0].mu", "no friction"),
    ([dict(GROUND, normal=[0, -0.5, np.sqrt(0.75)])], "surface[0].normal", "0.866 <= 0.9"),
    ([dict(GROUND, normal=[0, -0.05, np.sqrt(1 - 0.05**2)])], "surface[0].normal",
     "not level"),
    ([GROUND, {"name": "crate", "type": "box", "center": [0, 0.1, 0.3], "size": [0.4, 0.4, 0.6],
               "mu": 0.8}], "surface[1].center", "intersects the VH's start volume"),
    ([GROUND, {"name": "ceiling", "type": "plane", "point": [0, 0, 1.2], "normal": [0, 0, -1],
               "mu": 0.8}], "surface[1].point", "inside the solid of plane 'ceiling'"),
    ([{"name": "p", "type": "box", "center": [0, 0.05, -0.1], "size": [0.2, 0.5, 0.2],
       "mu": 0.8}], "surface[0].center", "a sole corner is off its edge"),
    ([{"name": "p", "type": "box", "center": [0, 1.5, -0.1], "size": [1, 1, 0.2], "mu": 0.8}],
     "surface", "no surface under the left foot"),
])
def test_refusals_name_the_key(surfaces, key, text):
    with pytest.raises(StudySpecError) as err:
        check_start_state(env_of(*surfaces))
    assert err.value.key == key and err.value.file == "t.toml" and err.value.fix
    assert text in str(err.value) and "\n" not in str(err.value)


def test_a_zero_normal_is_refused_by_the_parser():
    with pytest.raises(StudySpecError) as err:
        env_of(dict(GROUND, normal=[0, 0, 0]))
    assert err.value.key == "surface[0].normal" and "zero vector" in str(err.value)


def test_load_environment_checks_the_start(tmp_path):
    f = tmp_path / "raised.toml"
    f.write_text((ENVIRONMENTS_DIR / "env1.toml").read_text().replace(
        "point = [0.0, 0.0, 0.0]", "point = [0.0, 0.0, 0.3]"))
    with pytest.raises(StudySpecError) as err:
        load_environment(f)
    assert err.value.file == str(f) and err.value.key == "surface[0].point"
    assert load_environment(f, check_start=False).name == "env1"
