"""`pushrec view`: the 3D replay's scene, frame by frame, and its self-contained page."""

from __future__ import annotations

import base64
import json
import re
import sys

import numpy as np
import pytest
from report.util import PAPER

from pushrec_cosim.cli import main
from pushrec_cosim.config.run import ResolvedRun
from pushrec_cosim.model import body_geometry as bg
from pushrec_cosim.recovery import columns as C
from pushrec_cosim.study import load_study, run_study
from pushrec_cosim.study.export import collect

pytest.importorskip("meshcat", reason="the [view] extra is not installed")


@pytest.fixture(scope="module")
def table3(fake_table3):
    return fake_table3


@pytest.fixture(scope="module")
def scene(table3):
    from pushrec_cosim.report.replay_scene import build_scene

    _, (r,) = collect(table3)
    return r, build_scene(r.frame, ResolvedRun.model_validate(r.meta["params"]),
                          r.meta["summary"], title="t3")


def test_the_soles_stand_on_the_ground_and_the_push_acts_on_its_window(scene):
    r, s = scene
    assert len(s.times) == len(r.frame) == 91
    soles = {sh.name: sh for sh in s.shapes if "sole" in sh.name}
    assert len(soles) == 2
    for sh in soles.values():  # the held standing pose: each sole box's bottom at z = 0
        assert sh.kind == "box"
        assert sh.position[0, 2] - sh.size[2] / 2 == pytest.approx(0.0, abs=5e-3)
    push = next(a for a in s.arrows if a.name == "push")
    acting = np.linalg.norm(push.vector, axis=1) > 0
    params = r.meta["params"]["scenario"]["push"]
    want = (s.times >= params["onset"] - 1e-9) & (s.times < params["onset"]
                                                  + params["duration"] - 1e-9)
    assert acting.sum() == 10 and np.array_equal(acting, want)
    assert push.vector[acting][0] == pytest.approx(np.asarray(params["force"]) * 1e-3)
    # the arrow ends at the thorax, above the pelvis and below the head
    head = push.tail[acting][0] + push.vector[acting][0]
    assert 1.0 < head[2] < 1.6
    assert s.plans and s.plans[0]["P"] == pytest.approx(r.meta["summary"]["P"])


def test_sole_forces_point_up_from_inside_the_soles(scene):
    _, s = scene
    for a in s.arrows:
        if a.name == "push":
            continue
        f = a.vector[5] / 1e-3
        assert f[2] == pytest.approx(79.0 * 9.81 / 2, rel=0.02)  # the fake plant's shares
        sole = next(sh for sh in s.shapes if sh.name.startswith(a.name.removeprefix("force_")
                                                                .replace("foot", "sole")))
        d = a.tail[5] - sole.position[5]
        assert abs(d[0]) < bg.SOLE_HALF_WIDTH_M + 1e-6 and abs(d[1]) < 0.2


def test_the_com_is_projected_on_the_highest_patch_below_it(env2):
    from pushrec_cosim.report.replay_scene import _ground_z

    patches = env2.contact_patches(extent_m=2.5)
    assert _ground_z(patches, np.array([0.0, 0.0])) == pytest.approx(0.0)
    assert _ground_z(patches, np.array([0.0, 0.8])) == pytest.approx(0.3 * np.tan(np.pi / 6))
    assert _ground_z(patches, np.array([9.0, 9.0])) == 0.0  # beyond every patch


def _commands(page: str) -> list[dict]:
    import umsgpack

    blob = re.search(r"var commands = (\[.*?\]);", page, flags=re.S).group(1)
    return [umsgpack.unpackb(base64.b64decode(c)) for c in json.loads(blob)]


def test_the_page_is_self_contained_and_animates_every_shape(table3, tmp_path, capsys):
    out = tmp_path / "v.html"
    assert main(["view", str(table3), "--html", str(out), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    page = out.read_text()
    assert res["frames"] == 91 and res["size_bytes"] == len(page.encode())
    assert not re.search(r"<script[^>]+src=|<link[^>]+href=|https?://[^\s\"']+\.js", page)
    assert "MeshCat.Viewer" in page and "window.pushrecReplay" in page
    cmds = _commands(page)
    (anim,) = [c for c in cmds if c["type"] == "set_animation"]
    paths = {a["path"] for a in anim["animations"]}
    _, (r,) = collect(table3)
    import pinocchio as pin

    from pushrec_cosim.model.vh import urdf_path

    model = pin.buildModelFromUrdf(str(urdf_path()), pin.JointModelFreeFlyer())
    visual = pin.buildGeomFromUrdf(model, str(urdf_path()), pin.GeometryType.VISUAL)
    assert {f"/vh/{o.name}" for o in visual.geometryObjects} <= paths
    assert {"/arrows/push", "/com/ball", "/com/drop"} <= paths
    for a in anim["animations"]:
        for track in a["clip"]["tracks"]:
            assert len(track["keys"]) == 91
    assert any(c["type"] == "set_object" and c["path"] == "/plan/0/P" for c in cmds)
    assert r.frame[C.T].iloc[-1] == pytest.approx(0.9)


def test_default_page_goes_beside_the_results(table3, capsys):
    _, (r,) = collect(table3)
    assert main(["view", str(table3 / "runs" / f"{r.key}.parquet")]) == 0
    assert (table3 / f"view-{r.key}.html").is_file()
    assert "wrote" in capsys.readouterr().err


def test_bad_input_is_one_line_exit_2_and_nothing_written(table3, tmp_path, capsys,
                                                          monkeypatch):
    cases = [([str(tmp_path / "nowhere"), "--html", str(tmp_path / "a.html")],
              "results folder not found"),
             ([str(table3), "--html", str(tmp_path)], "is a folder, not a file"),
             ([str(table3), "--run", "zzz", "--html", str(tmp_path / "a.html")],
              "no finished run")]
    for argv, says in cases:
        assert main(["view", *argv]) == 2
        err = capsys.readouterr().err
        assert says in err and err.count("\n") == 1
    monkeypatch.setitem(sys.modules, "meshcat", None)
    assert main(["view", str(table3), "--html", str(tmp_path / "a.html")]) == 2
    assert "pip install 'pushrec-cosim[view]'" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_a_folder_of_several_runs_needs_run(tmp_path, capsys, monkeypatch):
    from study.util import SMALL

    (tmp_path / "small.toml").write_text(SMALL)
    monkeypatch.setenv("PUSHREC_RUN_FN", "pushrec_cosim.study.standin:run")
    run_study(load_study(tmp_path / "small.toml"), tmp_path / "s", progress=False)
    assert main(["view", str(tmp_path / "s"), "--html", str(tmp_path / "v.html")]) == 2
    err = capsys.readouterr().err
    assert "runs in this folder" in err and "--run KEY" in err and err.count("\n") == 1
    assert not (tmp_path / "v.html").exists()


def test_a_run_without_configurations_is_refused(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("PUSHREC_RUN_FN", "pushrec_cosim.study.standin:run")
    run_study(load_study(PAPER / "table4.toml"), tmp_path / "s", progress=False)
    assert main(["view", str(tmp_path / "s"), "--html", str(tmp_path / "v.html")]) == 2
    assert "no logged configurations" in capsys.readouterr().err
    assert not (tmp_path / "v.html").exists()


def test_the_report_links_each_runs_replay(table3, paper_like, tmp_path):
    from pushrec_cosim.report import write_report

    out = tmp_path / "rep" / "r.html"
    res = write_report([table3, paper_like[0]], html=out, keyframes=False, landing=False,
                       replays=True)
    page = out.read_text()
    links = re.findall(r'class="replay" data-replay="([^"]+)"', page)
    assert len(links) == 2 and res["timings"]["replays_s"] > 0
    for link in links:
        replay = (out.parent / link).read_text()
        assert link.startswith("r-replays/") and "MeshCat.Viewer" in replay
        assert any(c["type"] == "set_animation" for c in _commands(replay))
    # without --replays: no page, no link
    write_report([table3], html=tmp_path / "plain.html", keyframes=False, landing=False)
    assert 'class="replay"' not in (tmp_path / "plain.html").read_text()
    assert not (tmp_path / "plain-replays").exists()


@pytest.mark.slow
def test_the_landing_region_lies_on_the_patches_and_is_drawn(table3):
    from pushrec_cosim.report.replay import scene_commands
    from pushrec_cosim.report.replay_scene import build_scene

    _, (r,) = collect(table3)
    run = ResolvedRun.model_validate(r.meta["params"])
    s = build_scene(r.frame, run, r.meta["summary"], landing=True, spacing_m=0.1)
    assert s.landing is not None and len(s.landing) > 0
    patches = run.environment().contact_patches()
    assert all(any(p.contains(x, tol_m=1e-3) for p in patches) for x in s.landing)
    import umsgpack

    cmds = [umsgpack.unpackb(base64.b64decode(c)) for c in scene_commands(s).items]
    assert any(c["type"] == "set_object" and c["path"] == "/plan/landing" for c in cmds)
