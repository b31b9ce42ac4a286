"""Bad input gives clear errors that say the fix."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pushrec_cosim.cli import main
from pushrec_cosim.errors import PlannerInfeasible, StudySpecError
from pushrec_cosim.model.body_geometry import sole_rectangle_local
from pushrec_cosim.simple_model.api import plan
from pushrec_cosim.simple_model.contact import ContactSurface, table1_contacts
from pushrec_cosim.simple_model.fall_indicator import solve_fall_indicator
from pushrec_cosim.simple_model.static_region import static_region
from pushrec_cosim.simple_model.support_change import (
    SupportChangeConfig,
    default_limb,
    solve_support_change,
)


def test_com_below_surface():
    with pytest.raises(StudySpecError, match="COM"):
        plan("env1", (0.0, 0.0, -0.3), (0.0, 0.5, 0.0))


def test_com_below_the_slope():
    with pytest.raises(StudySpecError, match="below surface 'slope'"):
        plan("env2", (0.0, 2.0, 0.86), (0.0, 0.5, 0.0))


def test_nan_state():
    with pytest.raises(StudySpecError, match="no NaN"):
        plan("env1", (0.0, float("nan"), 0.86), (0.0, 0.5, 0.0))


def test_no_contacts():
    with pytest.raises(PlannerInfeasible, match="at least one contact"):
        solve_fall_indicator([], 79.0, np.array([0, 0, 0.86]), np.array([0, 0.5, 0]))
    with pytest.raises(PlannerInfeasible, match="no contacts"):
        static_region([], 79.0)


def test_zero_area_sole():
    flat = sole_rectangle_local().copy()
    flat[:, 0] = 0.0
    with pytest.raises(StudySpecError, match="zero or negative area"):
        ContactSurface("bad", np.zeros(3), np.eye(3), flat, 0.8, 700.0)


_STUDY = ('[study]\nname = "s"\n[scenario]\nenvironment = "env1"\n'
          '[scenario.push]\nforce = [0.0, 400.0, 0.0]\n')


def test_h_pst_below_one(tmp_path, capsys):
    with pytest.raises(PlannerInfeasible, match="h_pst"):
        solve_support_change(table1_contacts()[1:], 79.0, np.array([0, 0.2, 0.86]),
                             np.array([0, 0.8, 0]), [], default_limb(),
                             SupportChangeConfig(h_pst=0))
    study = tmp_path / "s.toml"
    study.write_text(_STUDY + '[method]\nh_pst = 0\n')
    assert main(["plan", "--study", str(study), "--com", "0,0,0.86", "--com-vel", "0,0.5,0"]
                ) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "method.h_pst" in err


@pytest.mark.parametrize(("method", "key"), [("step_time = -0.2", "method.step_time"),
                                             ('limb = "tail"', "method.limb")])
def test_bad_study_values(tmp_path, capsys, method, key):
    study = tmp_path / "s.toml"
    study.write_text(_STUDY + f"[method]\n{method}\n")
    assert main(["plan", "--env", "env1", "--study", str(study), "--com", "0,0,0.86",
                 "--com-vel", "0,0.5,0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and key in err


def test_plan_with_a_study_uses_the_closed_loops_times(capsys):
    """``pushrec plan --study`` plans with the run's post-step time on the controller clock
    (0.55 s / 4 rounded to 0.14 s: 0.56 s), as the closed loop does."""
    from pushrec_cosim.simple_model.timeline import TimelineConfig
    from pushrec_cosim.study import load_study

    path = Path(__file__).parents[2] / "studies" / "paper" / "table3.toml"
    run = load_study(path).base_run()
    cfg = TimelineConfig.from_run(run)
    assert cfg.post_step_time_s == pytest.approx(run.method.effective_post_step_time)
    assert cfg.post_step_time_s != pytest.approx(run.method.post_step_time)
    assert main(["plan", "--study", str(path), "--com", "0,0.11,0.86", "--com-vel",
                 "0.01,0.83,0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    expected = plan(run.environment(), (0, 0.11, 0.86), (0.01, 0.83, 0), config=cfg,
                    limb=run.method.limb)
    assert out["P"] == pytest.approx(expected.P.tolist(), abs=1e-9)


def test_cli_plan_json(capsys):
    assert main(["plan", "--env", "env1", "--com", "0,0,0.86", "--com-vel", "0,0.1,0",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["support_change"] is False and out["P"] is None
    assert set(out["timings"]) == {"fall_indicator_s", "support_change_s", "static_regions_s",
                                   "total_s"}
    for key in ("support_change", "limb", "P", "surface", "timings", "status"):
        assert key in out


def test_cli_bad_input_exit_2(capsys):
    assert main(["plan", "--env", "env1", "--com", "0,0,-1", "--com-vel", "0,0.1,0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "COM" in err
