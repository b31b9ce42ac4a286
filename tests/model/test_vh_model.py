"""The VH generator: counts, anthropometric figures, contact geometry, determinism."""

from __future__ import annotations

import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from pushrec_cosim.config.paths import CACHE_FOLDER
from pushrec_cosim.errors import ModelError
from pushrec_cosim.model import anthropometry as anth
from pushrec_cosim.model import body_geometry as geo
from pushrec_cosim.model.urdf_builder import build_tree
from pushrec_cosim.model.urdf_writer import urdf_text
from pushrec_cosim.model.vh import (
    REACH_PELVIS_ALLOWANCE_M,
    build_vh,
    joint_index_map,
    model_info,
    urdf_path,
)


@pytest.fixture(scope="module")
def vh():
    return build_vh()


@pytest.fixture(scope="module")
def robot(vh):
    return ET.fromstring(vh.urdf())


def test_counts(vh, robot):
    revolute = [j for j in robot.iter("joint") if j.get("type") == "revolute"]
    assert len(revolute) == 39 == vh.n_joints
    assert vh.dof == 45
    assert {j.get("type") for j in robot.iter("joint")} == {"revolute", "fixed"}
    assert tuple(j.get("name") for j in revolute) == vh.joint_names
    assert len(set(vh.joint_names)) == 39
    assert all(n.startswith(("left_", "right_", "lumbar_", "thoracic_", "neck_"))
               for n in vh.joint_names)


def test_every_link_has_an_inertial(robot):
    for link in robot.iter("link"):
        inertial = link.find("inertial")
        assert inertial is not None, link.get("name")
        assert float(inertial.find("mass").get("value")) > 0.0


def test_mass_stature_com(vh, robot):
    total = sum(float(x.get("value")) for x in robot.iter("mass"))
    assert abs(total - 79.0) <= 1e-9
    assert abs(vh.mass_kg - 79.0) <= 1e-9
    assert abs(vh.stature_m - 1.46) <= 0.02
    assert abs(vh.com_height_m - 0.86) <= 0.02
    assert abs(vh.com_position_world_m[0]) < 1e-12          # left-right symmetric


def test_head_top_is_the_stature(vh):
    tree = build_tree()
    head = tree.link("head")
    (sphere,) = head.shapes
    top = head.origin_world[2] + sphere.xyz[2] + sphere.size[0]
    assert top == pytest.approx(vh.stature_m, abs=1e-12)


def test_segment_masses_follow_de_leva_outside_the_trunk(vh):
    f = anth.mass_fractions(vh.trunk_mass_factor)
    base = anth.mass_fractions(1.0)
    ratios = {k: f[k] / base[k] for k in base if k not in anth.TRUNK}
    assert max(ratios.values()) - min(ratios.values()) < 1e-12   # one common scale
    assert sum(f[k] * (2 if k in anth.BILATERAL else 1) for k in f) == pytest.approx(1.0)


def test_soles_and_limbs(vh, robot):
    assert vh.sole_frames == {"left_foot": "left_sole", "right_foot": "right_sole"}
    np.testing.assert_allclose(vh.sole_positions_world_m["left_foot"], [-0.1, 0, 0])
    np.testing.assert_allclose(vh.sole_positions_world_m["right_foot"], [0.1, 0, 0])
    tree = build_tree()
    for limb, frame in vh.sole_frames.items():
        np.testing.assert_allclose(tree.link(frame).origin_world,
                                   vh.sole_positions_world_m[limb], atol=1e-12)
        (box,) = tree.link(frame).shapes
        # Bottom face of the foot box = the shared sole rectangle, on the sole plane.
        assert box.kind == "box"
        assert box.xyz[2] - box.size[2] / 2 == pytest.approx(0.0, abs=1e-12)
        lo = np.array(box.xyz[:2]) - np.array(box.size[:2]) / 2
        hi = np.array(box.xyz[:2]) + np.array(box.size[:2]) / 2
        rect = geo.sole_rectangle_local()
        np.testing.assert_allclose(lo, rect.min(axis=0), atol=1e-12)
        np.testing.assert_allclose(hi, rect.max(axis=0), atol=1e-12)
        g = vh.limbs[limb]
        assert g.sole_frame == frame and g.hip_joint in vh.joint_names
        hip_world = vh.com_position_world_m + g.hip_offset_from_com_m
        assert hip_world[0] == pytest.approx(vh.sole_positions_world_m[limb][0])
        assert hip_world[2] == pytest.approx(vh.hip_height_m)
        ankle = vh.sole_positions_world_m[limb] + [0, 0, geo.ANKLE_HEIGHT_M]
        hip_to_ankle = np.linalg.norm(hip_world - ankle)
        assert g.reach_m == pytest.approx(hip_to_ankle + REACH_PELVIS_ALLOWANCE_M)


def test_limits_are_human_like(vh):
    assert np.all(vh.lower_rad < 0.0) and np.all(vh.upper_rad > 0.0)  # standing inside
    assert np.all(vh.upper_rad - vh.lower_rad <= np.radians(240.0) + 1e-12)
    assert np.all(vh.effort_Nm > 0.0) and vh.effort_Nm.max() <= 300.0
    left = [n for n in vh.joint_names if n.startswith("left_")]
    for n in left:
        i, j = vh.joint_index(n), vh.joint_index("right_" + n[5:])
        assert (vh.lower_rad[i], vh.upper_rad[i], vh.effort_Nm[i]) == (
            vh.lower_rad[j], vh.upper_rad[j], vh.effort_Nm[j])


def test_urdf_is_deterministic(vh):
    assert urdf_text(build_tree()) == urdf_text(build_tree()) == vh.urdf()
    code = ("from pushrec_cosim.model.vh import build_vh; import hashlib; "
            "print(hashlib.sha256(build_vh().urdf().encode()).hexdigest())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    import hashlib
    assert out == hashlib.sha256(vh.urdf().encode()).hexdigest()


def test_urdf_path_is_outside_the_tree_and_stable(vh):
    p1, p2 = urdf_path(), urdf_path()
    assert p1 == p2 and p1.read_text() == vh.urdf()
    assert CACHE_FOLDER in p1.parts and p1.name.startswith("vh-")


def test_joint_index_map(vh):
    rng = np.random.default_rng(3)
    other = list(vh.joint_names) + ["left_sole_joint", "right_sole_joint"]
    order = rng.permutation(len(other))
    shuffled = [other[i] for i in order]
    idx = joint_index_map(shuffled)
    assert [shuffled[i] for i in idx] == list(vh.joint_names)
    x_vh = np.arange(39.0)
    x_other = np.full(len(shuffled), np.nan)
    x_other[idx] = x_vh
    np.testing.assert_array_equal(x_other[idx], x_vh)
    with pytest.raises(ModelError, match="missing"):
        joint_index_map(shuffled[1:] if shuffled[0] in vh.joint_names else shuffled[2:])


def test_model_info(vh):
    info = model_info()
    assert info["dof"] == 45 and len(info["joints"]) == 39
    assert info["mass"] == pytest.approx(79.0, abs=1e-9)
    assert {s["name"] for s in info["soles"]} == {"left_sole", "right_sole"}
    for s in info["soles"]:
        assert s["length"] == pytest.approx(geo.SOLE_HEEL_M + geo.SOLE_TOE_M)
        assert s["width"] == pytest.approx(2 * geo.SOLE_HALF_WIDTH_M)
    assert any("de Leva" in s for s in info["source"]) and info["notes"]


@pytest.mark.parametrize("args", [["model", "info"], ["model", "info", "--json"]])
def test_cli_model_info(args):
    import json

    exe = [sys.executable, "-c", "import sys; from pushrec_cosim.cli import main; "
           "sys.exit(main(sys.argv[1:]))", *args]
    res = subprocess.run(exe, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    if "--json" in args:
        assert json.loads(res.stdout)["dof"] == 45
    else:
        assert "45 dof" in res.stdout
