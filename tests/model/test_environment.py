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
    env = load_environment("step_and_wall")
    names = {p.name for p in env.contact_patches()}
    assert {"ground", "step.top", "step.back", "wall.left"} <= names
    top = env.patch("step.top")
    assert top.contains([0.0, 0.9, 0.15]) and not top.contains([0.0, 0.2, 0.15])
    np.testing.assert_allclose(env.patch("wall.left").normal_world, [-1, 0, 0], atol=1e-12)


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
