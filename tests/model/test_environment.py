"""Environments: the shipped files, their contact patches, and bad input."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers.paper import published

from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.model.environment import load_environment, tangent_frame

ENV2_TEXT = (Path(__file__).parents[2] / "studies/environments/env2.toml").read_text()


def test_env1_is_level_ground_mu_08():
    env = load_environment("env1")
    (ground,) = env.contact_patches()
    np.testing.assert_allclose(ground.normal_world, [0, 0, 1])
    assert ground.mu == 0.8
    assert ground.contains([-0.1, 0.0, 0.0]) and ground.contains([0.1, 0.0, 0.0])


def test_env2_slope_is_the_papers_plane():
    slope = load_environment("env2").patch("slope")
    # Paper: normal (0, -0.5, 0.87) (rounded), through (0, 0.5, 0), mu 0.8, 30 deg.
    np.testing.assert_allclose(slope.normal_world, [0, -0.5, 0.87], atol=0.005)
    assert np.degrees(np.arccos(slope.normal_world[2])) == pytest.approx(30.0, abs=1e-9)
    assert slope.signed_distance([0.0, 0.5, 0.0]) == pytest.approx(0.0, abs=1e-12)
    assert slope.mu == 0.8


def test_env2_slope_holds_table3_foot_within_its_printed_rounding():
    """Table III's new foot position P (studies/paper/table3.toml) is printed to 0.01 m.

    The rounded point itself is 2.4 mm below the exact 30 deg plane, so the 1 mm figure of
    the issue can only hold for the unrounded value: we check that the plane passes through
    the rounding box of P (|dy|, |dz| <= 5 mm) to 1 mm, and state the raw distance.
    """
    slope = load_environment("env2").patch("slope")
    p = published(3, "P")
    raw = slope.signed_distance(p)
    assert raw == pytest.approx(-0.0024167, abs=1e-6)
    # Point of the plane at the same (x, y): z = (y - 0.5) tan 30 deg = 0.1328 m: within the box.
    z_on_plane = (p[1] - 0.5) * np.tan(np.radians(30))
    assert abs(z_on_plane - p[2]) <= 0.005
    q = np.array([p[0], p[1], z_on_plane])
    assert slope.contains(q, tol_m=1e-3)
    assert np.linalg.norm(q - p) <= 0.005


def test_env2_ground_ends_where_the_slope_starts():
    env = load_environment("env2")
    ground, slope = env.patch("ground"), env.patch("slope")
    assert ground.contains([0.0, 0.49, 0.0]) and not ground.contains([0.0, 0.6, 0.0], tol_m=0)
    y = 0.8
    assert slope.contains([0.3, y, (y - 0.5) * np.tan(np.radians(30))])
    assert not slope.contains([0.3, 0.3, (0.3 - 0.5) * np.tan(np.radians(30))], tol_m=0)


def test_boxes_give_top_and_side_patches():
    env = load_environment("step15")
    names = {p.name for p in env.contact_patches()}
    assert {"step.top", "step.y_minus", "step.y_plus", "step.x_minus", "step.x_plus"} <= names
    top = env.patch("step.top")
    assert top.contains([0.0, 0.9, 0.15]) and not top.contains([0.0, 0.2, 0.15])
    assert top.clipped_by == () and top.base_name == ""
    np.testing.assert_allclose(env.patch("step.y_minus").normal_world, [0, -1, 0], atol=1e-12)


def test_the_paper_environments_keep_their_uncut_patch_names():
    assert [p.name for p in load_environment("env1").contact_patches()] == ["ground"]
    assert [p.name for p in load_environment("env2").contact_patches()] == ["ground", "slope"]


def _on_some(patches, point):
    return [p.name for p in patches if p.contains(np.asarray(point, float), tol_m=0.0)]


def test_the_ground_is_cut_by_the_step_with_the_clearance():
    from pushrec_cosim.config.defaults import OBSTACLE_CLEARANCE_M as c

    env = load_environment("step15")  # box x in [-1, 1], y in [0.25, 1.25], 0.15 m high
    ground = [p for p in env.contact_patches() if p.base_name == "ground"]
    assert [p.name for p in ground] == ["ground#1", "ground#2", "ground#3", "ground#4"]
    assert all(p.clipped_by == ("step",) for p in ground)
    # inside the footprint grown by the clearance: no ground; outside it: some ground piece
    for x, y in [(0.0, 0.5), (-0.9, 0.26), (0.99, 1.24), (0.0, 0.25 - c / 2), (1 + c / 2, 0.5)]:
        assert not _on_some(ground, [x, y, 0.0]), (x, y)
    for x, y in [(0.0, 0.25 - 1.01 * c), (0.0, 1.25 + 1.01 * c), (-1 - 1.01 * c, 0.5),
                 (0.0, -2.0), (3.0, 3.0)]:
        assert _on_some(ground, [x, y, 0.0]), (x, y)


def test_a_sole_anywhere_on_a_ground_piece_stays_off_the_step():
    """The planner puts the whole sole inside one piece: then it cannot touch the box."""
    from pushrec_cosim.geometry import clip_by_polygon, inset_halfplanes
    from pushrec_cosim.geometry.polygon import halfplane_intersection, halfplanes_of_polygon
    from pushrec_cosim.model.body_geometry import sole_rectangle_local

    env = load_environment("step15")
    sole = sole_rectangle_local()
    box = np.array([[-1.0, 0.25], [1.0, 0.25], [1.0, 1.25], [-1.0, 1.25]])
    for p in env.contact_patches():
        if p.base_name != "ground":
            continue
        ankles = halfplane_intersection(*inset_halfplanes(
            *halfplanes_of_polygon(p.vertices_local), sole))
        for u in ankles:  # the corners of where the ankle may be (world = local + origin)
            at = sole + p.origin_world[:2] + u
            overlap = clip_by_polygon(at, box)
            assert len(overlap) < 3, (p.name, u)


def test_solids_cut_box_tops_and_side_faces_too():
    env = load_environment("step_and_wall")  # the wall (x 0.6..0.8) crosses the step
    by = {p.name: p.clipped_by for p in env.contact_patches()}
    assert by["step.top#1"] == ("wall",) and by["step.top#2"] == ("wall",)
    tops = [p for p in env.contact_patches() if p.base_name == "step.top"]
    assert not _on_some(tops, [0.7, 0.9, 0.15]) and _on_some(tops, [0.0, 0.9, 0.15])
    assert _on_some(tops, [0.9, 0.9, 0.15])
    # the ground is cut by both solids; the wall's faces above the step are kept
    assert set(by["ground#1"]) <= {"step", "wall"} and "wall.top" in by
    walls = [p for p in env.contact_patches() if p.base_name == "wall.x_minus"]
    assert _on_some(walls, [0.6, 0.9, 1.0]) and not _on_some(walls, [0.6, 0.9, 0.1])


@pytest.mark.parametrize("z_centre, cuts", [(0.075, True), (0.4, False), (-0.075, False)])
def test_only_solids_low_over_a_patch_cut_it(z_centre, cuts):
    from pushrec_cosim.model.environment import parse_environment

    env = parse_environment({"environment": {"name": "t"}, "surface": [
        {"name": "ground", "type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "mu": 0.8},
        {"name": "b", "type": "box", "center": [0, 2.0, z_centre], "size": [1, 1, 0.15],
         "mu": 0.8}]})  # 0.4: a shelf above the sole's height; -0.075: flush with the ground
    ground = [p for p in env.contact_patches() if p.base_name in ("ground", "")
              and p.name.startswith("ground")]
    assert (len(ground) > 1) == cuts
    assert bool(_on_some(ground, [0.0, 2.0, 0.0])) != cuts


def test_model_env_json_lists_the_cut_patches():
    out = subprocess.run([sys.executable, "-m", "pushrec_cosim.cli", "model", "env", "step15",
                          "--json"], capture_output=True, text=True, check=True)
    import json

    d = json.loads(out.stdout)
    ground = [p for p in d["patches"] if p["base_name"] == "ground"]
    assert len(ground) == 4 and all(p["clipped_by"] == ["step"] for p in ground)
    assert all(len(p["vertices"]) >= 3 and p["mu"] == 0.8 for p in d["patches"])
    assert d["start"] == {"supports": {"left_foot": "ground#1", "right_foot": "ground#1"},
                          "mu": 0.8}


@pytest.mark.parametrize("n", [[0, 0, 1], [0, -0.5, np.sqrt(0.75)], [1, 0, 0], [0.6, 0, 0.8]])
def test_tangent_frame_is_a_rotation_with_the_normal_last(n):
    r = tangent_frame(np.asarray(n, float))
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)
    np.testing.assert_allclose(r[:, 2], n, atol=1e-12)


BAD = {
    "non-unit normal": (ENV2_TEXT.replace("0.8660254037844386", "0.87"), "surface[1].normal"),
    "negative mu": (ENV2_TEXT.replace("mu = 0.8", "mu = -0.1", 1), "surface[0].mu"),
    "nan": (ENV2_TEXT.replace("point = [0.0, 0.5, 0.0]", "point = [0.0, nan, 0.0]"),
            "surface[1].point"),
    "unknown key": (ENV2_TEXT.replace('name = "slope"', 'name = "slope"\ncolour = "red"'),
                    "surface[1].colour"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_environment_names_file_and_key(tmp_path, case):
    text, key = BAD[case]
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(StudySpecError) as err:
        load_environment(f)
    assert err.value.file == str(f) and err.value.key.startswith(key)
    assert str(f) in str(err.value) and key in str(err.value)


@pytest.mark.parametrize("case", sorted(BAD))
def test_cli_exits_2_with_one_line(tmp_path, case):
    text, key = BAD[case]
    f = tmp_path / "bad.toml"
    f.write_text(text)
    out = subprocess.run([sys.executable, "-m", "pushrec_cosim.cli", "model", "env", str(f)],
                         capture_output=True, text=True)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0] and "Traceback" not in out.stderr
    assert out.stdout == ""


def test_shipped_environments_are_found_in_a_checkout_and_in_a_wheel_install(tmp_path):
    from pushrec_cosim.model.environment import ENVIRONMENTS_DIR, environments_dir

    assert ENVIRONMENTS_DIR.name == "environments" and (ENVIRONMENTS_DIR / "env2.toml").is_file()
    # a wheel install: the package in site-packages, no studies/ beside it
    fake = tmp_path / "lib" / "site-packages" / "pushrec_cosim" / "model" / "environment.py"
    assert environments_dir(fake, tmp_path) == tmp_path / "share" / "pushrec-cosim" / "environments"


@pytest.mark.slow
def test_the_wheel_ships_the_environments(tmp_path):
    """pyproject's data-files put studies/environments/*.toml where environments_dir looks.

    Built from a copy of the sources, so that the checkout gets no build/ or egg-info."""
    import shutil
    import zipfile

    root = Path(__file__).resolve().parents[2]
    src = tmp_path / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(root / name, src / name)
    shutil.copytree(root / "pushrec_cosim", src / "pushrec_cosim",
                    ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(root / "studies" / "environments", src / "studies" / "environments")
    subprocess.run([sys.executable, "-m", "pip", "wheel", str(src), "--no-deps", "-q", "-w",
                    str(tmp_path / "dist")], check=True, capture_output=True)
    (wheel,) = (tmp_path / "dist").glob("pushrec_cosim-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    shipped = sorted(p.name for p in (root / "studies" / "environments").glob("*.toml"))
    data = sorted(n.rsplit("/", 1)[1] for n in names
                  if "/data/share/pushrec-cosim/environments/" in n)
    assert data == shipped
