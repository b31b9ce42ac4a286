"""Walls and rails in environment files: their boxes, patches, the shipped env3/env4, refusals."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.model.environment import (
    BoxSpec,
    RailSpec,
    WallSpec,
    box_rotation,
    load_environment,
    parse_environment,
)

ENVS = Path(__file__).parents[2] / "studies" / "environments"
ENV3_TEXT = (ENVS / "env3.toml").read_text()
ENV4_TEXT = (ENVS / "env4.toml").read_text()
GROUND = {"name": "ground", "type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "mu": 0.8}


def _env(*surfaces):
    return parse_environment({"environment": {"name": "t"}, "surface": [GROUND, *surfaces]})


def _box_corners(b: BoxSpec) -> np.ndarray:
    r, half = box_rotation(b.rpy_deg), np.asarray(b.size) / 2
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    return np.asarray(b.center) + (signs * half) @ r.T


def test_env3_wall_face_is_the_plane_x_05_facing_the_vh():
    env = load_environment("env3")
    (wall,) = [s for s in env.surfaces if isinstance(s, WallSpec)]
    (box,) = [s for s in env.solids if isinstance(s, BoxSpec)]
    assert box.name == wall.name == "wall" and box.mu == wall.mu
    c = _box_corners(box)
    np.testing.assert_allclose(c.min(axis=0), [0.5, -2.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(c.max(axis=0), [0.7, 2.0, 2.0], atol=1e-12)
    front = env.patch("wall.front")
    np.testing.assert_allclose(front.normal_world, [-1, 0, 0], atol=1e-12)
    # parallel to the sagittal plane, 0.4 m right of the right ankle (x = 0.1)
    assert front.signed_distance([0.1, 0.0, 0.0]) == pytest.approx(0.4, abs=1e-12)
    assert front.contains([0.5, 1.9, 1.9]) and front.contains([0.5, -1.9, 0.1])
    assert not front.contains([0.5, 2.1, 1.0], tol_m=0) and not front.contains([0.4, 0, 1])
    names = {p.name for p in env.contact_patches()}
    assert {"wall.front", "wall.back", "wall.top", "wall.left_end", "wall.right_end"} <= names
    # right and left as seen facing the front (looking +x: right is -y)
    np.testing.assert_allclose(env.patch("wall.right_end").normal_world, [0, -1, 0], atol=1e-12)
    # the wall stands on the ground: the ground is cut beside it, the start is on the ground
    ground = [p for p in env.contact_patches() if p.base_name == "ground"]
    assert ground and all(p.clipped_by == ("wall",) for p in ground)
    assert not any(p.contains([0.51, 0.0, 0.0], tol_m=0) for p in ground)


def test_a_wall_equals_the_box_written_by_hand():
    """The wall machinery is the box's: same patches as the equivalent box surface."""
    wall = _env({"name": "w", "type": "wall", "point": [0.0, 0.8, 0.0],
                 "normal": [0.0, -1.0, 0.0], "width": 3.0, "height": 1.5, "mu": 0.5})
    box = _env({"name": "w", "type": "box", "center": [0.0, 0.9, 0.75],
                "size": [0.2, 3.0, 1.5], "rpy_deg": [0.0, 0.0, -90.0], "mu": 0.5})
    pw, pb = wall.contact_patches(), box.contact_patches()
    assert len(pw) == len(pb)
    for a, b in zip(pw, pb, strict=True):
        np.testing.assert_allclose(a.vertices_world, b.vertices_world, atol=1e-12)
        np.testing.assert_allclose(a.normal_world, b.normal_world, atol=1e-12)
    front = wall.patch("w.front")
    np.testing.assert_allclose(front.normal_world, [0, -1, 0], atol=1e-12)
    assert front.signed_distance([0, 0, 0]) == pytest.approx(0.8)


def test_env4_rail_top_and_sides_at_hip_height():
    from pushrec_cosim.model.vh import build_vh

    env = load_environment("env4")
    (rail,) = [s for s in env.surfaces if isinstance(s, RailSpec)]
    top = env.patch("rail.top")
    np.testing.assert_allclose(top.normal_world, [0, 0, 1], atol=1e-12)
    assert top.origin_world[2] == pytest.approx(0.80)
    assert abs(top.origin_world[2] - build_vh().hip_height_m) < 0.03  # at hip height
    assert top.contains([0.0, 0.45, 0.8]) and not top.contains([0.0, 0.35, 0.8], tol_m=0)
    near = env.patch("rail.y_minus")  # the side facing the VH
    np.testing.assert_allclose(near.normal_world, [0, -1, 0], atol=1e-12)
    assert near.contains([0.3, 0.4, 0.77]) and not near.contains([0.3, 0.4, 0.7], tol_m=0)
    # raised: the ground under it is not cut, and a sole's swing passes under it
    assert [p.name for p in env.contact_patches() if p.base_name in ("", "ground")
            and p.name.startswith("ground")] == ["ground"]
    from pushrec_cosim.model.swing_clearance import swing_obstacles

    assert swing_obstacles(env, np.array([-0.1, 0.0, 0.0]), np.array([-0.1, 0.6, 0.0])) == []
    assert rail.box().size == (2.0, 0.1, 0.05)


def test_a_rotated_rail_has_its_sides_turned():
    env = _env({"name": "r", "type": "rail", "center": [0.5, 0.5, 1.0], "length": 1.0,
                "yaw_deg": 90.0, "mu": 0.7})  # along y, default section
    side = env.patch("r.y_minus")  # box y = world -x after the 90 deg yaw
    np.testing.assert_allclose(side.normal_world, [1, 0, 0], atol=1e-12)
    top = env.patch("r.top")
    lo, hi = top.vertices_world.min(axis=0), top.vertices_world.max(axis=0)
    np.testing.assert_allclose(hi - lo, [0.1, 1.0, 0.0], atol=1e-12)  # RAIL_WIDTH_M across


def test_model_env_json_describes_walls(tmp_path):
    out = subprocess.run([sys.executable, "-m", "pushrec_cosim.cli", "model", "env", "env3",
                          "--json"], capture_output=True, text=True, check=True)
    d = json.loads(out.stdout)
    assert [s["type"] for s in d["surfaces"]] == ["plane", "wall"]
    assert [s["type"] for s in d["solids"]] == ["plane", "box"]
    front = next(p for p in d["patches"] if p["name"] == "wall.front")
    assert front["normal"] == [-1.0, 0.0, 0.0]
    assert {v[0] for v in front["vertices"]} == {0.5}


def _wall(**kw):
    d = {"name": "wall", "type": "wall", "point": [0.5, 0.0, 0.0], "normal": [-1.0, 0.0, 0.0],
         "width": 4.0, "height": 2.0, "mu": 0.6}
    d.update(kw)
    return d


BAD = {  # (surface, key, words of the message)
    "tilted wall": (_wall(normal=[-0.8, 0.0, 0.6]), "surface[1].normal", "horizontal"),
    "non-unit wall normal": (_wall(normal=[-2.0, 0.0, 0.0]), "surface[1].normal", "unit"),
    "zero width": (_wall(width=0.0), "surface[1].width", "greater than 0"),
    "negative height": (_wall(height=-1.0), "surface[1].height", "greater than 0"),
    "wall with a size": (_wall(size=[1, 1, 1]), "surface[1].size", ""),
    "rail without length": ({"name": "r", "type": "rail", "center": [0, 0.5, 0.8], "mu": 0.8},
                            "surface[1].length", "missing"),
    "rail zero thickness": ({"name": "r", "type": "rail", "center": [0, 0.5, 0.8],
                             "length": 1.0, "thickness": 0.0, "mu": 0.8},
                            "surface[1].thickness", "greater than 0"),
    "rail as text": ({"name": "r", "type": "rail", "center": [0, 0.5, 0.8], "length": "1",
                      "mu": 0.8}, "surface[1].length", ""),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_walls_and_rails_name_the_key(case):
    surface, key, words = BAD[case]
    with pytest.raises(StudySpecError) as err:
        parse_environment({"environment": {"name": "t"}, "surface": [GROUND, surface]},
                          file="bad.toml")
    assert err.value.key == key, str(err.value)
    assert words in str(err.value) and "bad.toml" in str(err.value)


def test_a_wall_through_the_vh_is_refused_naming_its_point(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text(ENV3_TEXT.replace("point = [0.5, 0.0, 0.0]", "point = [0.15, 0.0, 0.0]"))
    with pytest.raises(StudySpecError, match="wall 'wall' intersects") as err:
        load_environment(f)
    assert err.value.key == "surface[1].point" and err.value.file == str(f)


def test_a_rail_through_the_vh_is_refused_naming_its_centre(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text(ENV4_TEXT.replace("center = [0.0, 0.45, 0.775]", "center = [0.0, 0.0, 0.775]"))
    with pytest.raises(StudySpecError, match="rail 'rail' intersects") as err:
        load_environment(f)
    assert err.value.key == "surface[1].center"


def test_cli_refuses_a_tilted_wall_on_one_line(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text(ENV3_TEXT.replace("normal = [-1.0, 0.0, 0.0]", "normal = [-0.8, 0.0, 0.6]"))
    out = subprocess.run([sys.executable, "-m", "pushrec_cosim.cli", "model", "env", str(f)],
                         capture_output=True, text=True)
    assert out.returncode == 2 and out.stdout == ""
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "surface[1].normal" in lines[0] and str(f) in lines[0]
