"""config/: one source for every default, and the docs state the code's defaults."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from pushrec_cosim.config import defaults as D
from pushrec_cosim.config.settings import ControllerSettings, PlantSettings
from pushrec_cosim.study.schema import MethodFile
from pushrec_cosim.wbc.controller import ControllerParams

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", list(ControllerSettings.model_fields))
def test_studies_doc_states_each_controller_default(name):
    """docs/studies.md's [method.controller] row gives each setting's default as coded."""
    row = next(line for line in (ROOT / "docs" / "studies.md").read_text().splitlines()
               if line.startswith("| `[method.controller]`"))
    default = ControllerSettings.model_fields[name].default
    m = re.search(rf"`{name}` \(([^;)]+)", row)
    assert m is not None, f"docs/studies.md does not list {name}"
    assert m.group(1).strip('"') == str(default)


def test_controller_params_from_default_settings_are_the_dataclass_defaults():
    """A run with no [method.controller] table gives the controller its own defaults, so
    the two classes cannot drift apart (the initial contacts' mu comes from the
    environment, 0.8 in env1)."""
    from pushrec_cosim.study import load_study

    run = load_study(ROOT / "studies" / "paper" / "table4.toml").base_run()
    params = ControllerParams.from_run(run)
    assert params == ControllerParams(w_omega=run.method.w_omega)


def test_schema_defaults_come_from_config():
    m = MethodFile()
    assert (m.reflex_time, m.step_time, m.post_step_time, m.h_pst) == (
        D.REFLEX_TIME_S, D.STEP_TIME_S, D.POST_STEP_TIME_S, D.H_PST)
    assert PlantSettings().solver_iterations == D.PLANT_SOLVER_ITERATIONS


def test_a_controller_setting_is_a_design_factor_and_changes_the_key(tmp_path):
    from pushrec_cosim.study import load_study

    text = (ROOT / "studies" / "paper" / "table4.toml").read_text()
    text = text[:text.index("[reference]")] + (
        '[design]\ntype = "list"\n'
        'factors = { "method.controller.cop_margin_m" = [0.02, 0.01] }\n')
    path = tmp_path / "s.toml"
    path.write_text(text)
    runs = load_study(path).runs()
    assert [r.method.controller.cop_margin_m for r in runs] == [0.02, 0.01]
    assert runs[0].key != runs[1].key
    assert ControllerParams.from_run(runs[1]).cop_margin_m == 0.01


def test_the_hand_dampers_settings_reach_the_controller(tmp_path):
    """The hand approach damper's and the brace clearance's settings are study factors."""
    from pushrec_cosim.study import load_study

    text = (ROOT / "studies" / "paper" / "table4.toml").read_text()
    text = text[:text.index("[reference]")] + (
        '[method.controller]\nhand_touch_speed = 0.2\nhand_approach_time_s = 0.04\n'
        'hand_approach_weight = 10.0\nbrace_clearance_m = 0.1\n'
        'brace_clearance_safety_m = 0.03\nbrace_clearance_time_s = 0.06\n'
        'brace_clearance_weight = 20.0\n')
    path = tmp_path / "s.toml"
    path.write_text(text)
    run = load_study(path).base_run()
    p = ControllerParams.from_run(run)
    assert (p.hand_approach.touch_speed_m_s, p.hand_approach.time_s,
            p.hand_approach.weight) == (0.2, 0.04, 10.0)
    b = p.brace_clearance
    assert (b.influence_m, b.safety_m, b.time_s, b.weight) == (0.1, 0.03, 0.06, 20.0)
    assert b.links == D.BRACE_CLEARANCE_LINKS
    assert run.key != load_study(ROOT / "studies" / "paper" / "table4.toml").base_run().key
