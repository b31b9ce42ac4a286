"""The replay and the report in a real browser: headless Chromium (Debian's package).

Slow: each page is opened in a fresh Chromium. Skipped, with the reason, when Chromium is
not installed (``scripts/test.sh`` installs Debian's ``chromium`` when it runs the slow
tests and it is missing).
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.slow

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--use-gl=swiftshader",
         "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--window-size=1200,800", "--virtual-time-budget=4000", "--enable-logging=stderr",
         "--v=0"]


@pytest.fixture
def chromium(tmp_path):
    if CHROMIUM is None:
        pytest.skip("headless Chromium is not installed (Debian package chromium; "
                    "scripts/test.sh installs it for the slow tests)")

    def run(url: str, *args: str) -> subprocess.CompletedProcess:
        profile = tmp_path / f"profile{len(list(tmp_path.glob('profile*')))}"
        return subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *args, url],
                              capture_output=True, text=True, timeout=180)

    return run


def _errors(stderr: str) -> list[str]:
    """The page's script errors in Chromium's console log."""
    return [ln for ln in stderr.splitlines() if "CONSOLE" in ln and
            re.search(r"Uncaught|Error", ln)]


def _png(path: Path) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB"), dtype=int)


def _vh_pixels(img: np.ndarray) -> int:
    """Pixels of the VH's right side (orange, shaded), which nothing else in the scene is."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return int(((r > 150) & (g > 60) & (g < 150) & (b < 90) & (r - g > 60)).sum())


@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    """A replay page of Table III for 0.9 s on the fake plant (see test_replay)."""
    pytest.importorskip("meshcat", reason="the [view] extra is not installed")
    from helpers.fake_run import fake_paper_results

    from pushrec_cosim.cli import main

    root = tmp_path_factory.mktemp("browser")
    results = fake_paper_results(root, 3)
    assert main(["view", str(results), "--html", str(root / "v.html")]) == 0
    return root / "v.html"


def test_the_replay_draws_the_vh_without_script_errors(chromium, replay, tmp_path):
    dom = chromium(replay.as_uri() + "#t=0.05", "--dump-dom")
    assert dom.returncode == 0, dom.stderr[-2000:]
    html = re.search(r"<html[^>]*>", dom.stdout).group(0)
    assert 'data-pushrec-loaded="1"' in html and 'data-pushrec-errors="0"' in html, html
    assert not _errors(dom.stderr)
    shot = tmp_path / "replay.png"
    res = chromium(replay.as_uri() + "#t=0.05", f"--screenshot={shot}")
    assert res.returncode == 0 and shot.is_file(), res.stderr[-2000:]
    img = _png(shot)
    assert img.shape[:2] == (800, 1200)
    scene = img[220:, 450:950]  # below the caption, left of the controls
    assert len(np.unique(scene.reshape(-1, 3), axis=0)) > 500  # not a blank canvas
    assert _vh_pixels(scene) > 300


def test_the_replay_moves_with_the_time_slider(chromium, replay, tmp_path):
    shots = []
    for t in ("0.05", "0.5"):
        shot = tmp_path / f"t{t}.png"
        assert chromium(replay.as_uri() + f"#t={t}", f"--screenshot={shot}").returncode == 0
        shots.append(_png(shot)[:, 450:950])  # right of the caption, left of the controls
    # the push arrow (red) shows while the push acts (0 to 0.1 s), not at 0.5 s
    red = [int(((s[..., 0] > 170) & (s[..., 1] < 80) & (s[..., 2] < 80)).sum()) for s in shots]
    assert red[0] > 20 > red[1], red


def test_the_report_opens_without_script_errors(chromium, paper_like, tmp_path):
    from pushrec_cosim.report import write_report

    out = tmp_path / "report.html"
    write_report(paper_like, html=out, pdf=None, keyframes=False, landing=False, title="t")
    shot = tmp_path / "report.png"
    res = chromium(out.as_uri(), f"--screenshot={shot}")
    assert res.returncode == 0 and shot.is_file(), res.stderr[-2000:]
    assert not _errors(res.stderr)
    img = _png(shot)
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 50  # text and figures, not blank
