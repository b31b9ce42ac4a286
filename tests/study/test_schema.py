"""Study files: defaults, cross-field rules, resolution and the run key."""

from __future__ import annotations

import subprocess
import sys
import tomllib

import pytest
from study.util import SWEEPS

from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.study import load_study, parse_study

MINIMAL = {"study": {"name": "m"}, "scenario": {"push": {"force": [0.0, 600.0, 0.0]}}}


def _with(**sections):
    data = {k: dict(v) for k, v in MINIMAL.items()}
    for k, v in sections.items():
        data[k] = {**data.get(k, {}), **v}
    return data


def test_defaults_are_table_ii():
    run = parse_study(MINIMAL).base_run()
    m = run.method
    assert (m.reflex_time, m.step_time, m.post_step_time, m.h_pst) == (0.1, 0.2, 0.55, 4)
    assert (m.controller_period, m.w_v, m.w_omega, m.w_t) == (0.01, 1.0, 1.0, 1.0)
    assert (m.limb, m.reaction) == ("left_foot", "contact_change")
    assert run.scenario.push.link == "pelvis" and run.scenario.push.duration == 0.1
    assert run.scenario.duration == 3.0 and run.scenario.environment == "env1"
    assert run.plant.time_step == 0.001 and run.plant.steps_per_period == 10


def test_post_step_rounding_rule_is_explicit():
    m = parse_study(MINIMAL).base_run().method
    # 0.55 s / 4 = 0.1375 s = 13.75 periods: "nearest" (default) puts it on 14 periods.
    assert (m.planner_step_periods, m.planner_step, m.effective_post_step_time) == \
        (14, 0.14, 0.56)
    floor = parse_study(_with(method={"horizon_rounding": "floor"})).base_run().method
    assert floor.planner_step_periods == 13
    exact = parse_study(_with(method={"post_step_time": 0.56, "horizon_rounding": "exact"}))
    assert exact.base_run().method.planner_step_periods == 14
    with pytest.raises(StudySpecError, match="not a whole number") as err:
        parse_study(_with(method={"horizon_rounding": "exact"}))
    assert err.value.key == "method.post_step_time"


def test_push_from_magnitude_and_direction():
    def push(direction):
        data = _with()
        data["scenario"] = {"push": {"magnitude": 500.0, "direction_deg": direction}}
        return parse_study(data).base_run().scenario.push

    assert push(0.0).force == (0.0, 500.0, 0.0)     # forward (+y)
    assert push(90.0).force == (-500.0, 0.0, 0.0)   # left (-x)
    assert push(180.0).force == (0.0, -500.0, 0.0)  # backward
    p = push(45.0)
    assert p.magnitude == 500.0 and p.impulse_Ns == pytest.approx(50.0)
    # the force form gets its direction too: Table V's (-300, 400) N
    data = _with()
    data["scenario"] = {"push": {"force": [-300.0, 400.0, 0.0]}}
    p = parse_study(data).base_run().scenario.push
    assert p.magnitude == 500.0 and p.direction_deg == pytest.approx(36.869897646, abs=1e-8)


def test_key_is_stable_and_canonical():
    a = parse_study(MINIMAL).base_run()
    b = parse_study(_with(method={"step_time": 0.2, "h_pst": 4})).base_run()
    c = parse_study(_with(method={"step_time": 0.21})).base_run()
    assert a.key == b.key and a.key != c.key and len(a.key) == 16
    int(a.key, 16)
    data = _with()
    data["method"] = {"w_v": 1}  # an int written for a float: same parameters
    assert parse_study(data).base_run().key == a.key
    # the study name is not a parameter
    assert parse_study({**MINIMAL, "study": {"name": "other"}}).base_run().key == a.key
    # same key in another process (no dependence on hash seeds or object ids)
    code = ("from pushrec_cosim.study import parse_study; import json,sys; "
            "print(parse_study(json.loads(sys.argv[1])).base_run().key)")
    import json
    out = subprocess.run([sys.executable, "-c", code, json.dumps(MINIMAL)],
                         capture_output=True, text=True, check=True)
    assert out.stdout.strip() == a.key


def test_resolved_run_round_trips_json_and_embeds_the_environment():
    from pushrec_cosim.study import ResolvedRun

    run = parse_study(_with(scenario={"environment": "env2"})).base_run()
    back = ResolvedRun.from_json(run.to_json())
    assert back == run and back.key == run.key
    env = back.environment()
    assert env.name == "env2" and {p.name for p in env.contact_patches()} >= {"slope"}


def test_environment_path_is_relative_to_the_study(tmp_path):
    (tmp_path / "envs").mkdir()
    env2 = (SWEEPS.parent / "environments" / "env2.toml").read_text()
    (tmp_path / "envs" / "mine.toml").write_text(env2)
    p = tmp_path / "s.toml"
    p.write_text('[study]\nname = "p"\n[scenario]\nenvironment = "envs/mine.toml"\n'
                 '[scenario.push]\nforce = [0.0, 600.0, 0.0]\n')
    s = load_study(p)
    shipped = parse_study(_with(scenario={"environment": "env2"})).base_run()
    assert s.base_run().key == shipped.key  # same content, same key
    s2 = parse_study(tomllib.loads(s.to_toml()))  # the resolved copy loads from anywhere
    assert s2.base_run().key == s.base_run().key


def test_environment_levels_of_the_design_are_written_out_absolute(tmp_path):
    """A results folder's study.toml loads from anywhere: the design's environment files
    too (studies/hands/wall_push.toml has two), with the same run keys."""
    (tmp_path / "envs").mkdir()
    env2 = (SWEEPS.parent / "environments" / "env2.toml").read_text()
    (tmp_path / "envs" / "mine.toml").write_text(env2)
    p = tmp_path / "s.toml"
    p.write_text('[study]\nname = "p"\n[scenario]\nenvironment = "env1"\n'
                 '[scenario.push]\nforce = [0.0, 600.0, 0.0]\n[design]\n'
                 'type = "full_factorial"\n'
                 'factors = { "scenario.environment" = ["env1", "envs/mine.toml"] }\n')
    s = load_study(p)
    elsewhere = tmp_path / "results"
    elsewhere.mkdir()
    (elsewhere / "study.toml").write_text(s.to_toml())
    again = load_study(elsewhere / "study.toml")
    assert [r.key for r in again.runs()] == [r.key for r in s.runs()]
    assert "slope" in {q.name for q in again.runs()[1].environment().contact_patches()}


def test_full_factorial_order_and_resolved_toml_round_trip(small_study):
    s = load_study(small_study)
    assert s.factors == ["method.step_time", "scenario.push.magnitude"]
    assert s.points == ({"method.step_time": 0.15, "scenario.push.magnitude": 300.0},
                        {"method.step_time": 0.15, "scenario.push.magnitude": 1500.0},
                        {"method.step_time": 0.2, "scenario.push.magnitude": 300.0},
                        {"method.step_time": 0.2, "scenario.push.magnitude": 1500.0},
                        {"method.step_time": 0.25, "scenario.push.magnitude": 300.0},
                        {"method.step_time": 0.25, "scenario.push.magnitude": 1500.0})
    for run, point in zip(s.runs(), s.points, strict=True):
        assert all(run.get(k) == v for k, v in point.items())
    again = parse_study(tomllib.loads(s.to_toml()))
    assert [r.key for r in again.runs()] == [r.key for r in s.runs()]


def _design(design):
    return parse_study({**MINIMAL, "design": design})


def test_list_one_at_a_time_and_ranges():
    s = _design({"type": "list", "factors": {"method.w_v": [1.0, 2.0],
                                             "method.w_omega": [3.0, 4.0]}})
    assert s.points == ({"method.w_v": 1.0, "method.w_omega": 3.0},
                        {"method.w_v": 2.0, "method.w_omega": 4.0})
    s = _design({"type": "one_at_a_time", "factors": {
        "method.step_time": [0.15, 0.2, 0.25],
        "method.w_omega": {"low": 1.0, "high": 3.0, "levels": 3}}})
    # base first; base values (step 0.2, w_omega 1) are not repeated
    assert s.points == ({}, {"method.step_time": 0.15}, {"method.step_time": 0.25},
                        {"method.w_omega": 2.0}, {"method.w_omega": 3.0})
    s = _design({"type": "full_factorial", "factors": {"method.h_pst": [2, 4, 5]}})
    assert [r.method.h_pst for r in s.runs()] == [2, 4, 5]


def test_names_vary_for_categorical_keys_only():
    s = _design({"type": "full_factorial", "factors": {
        "scenario.push.link": ["pelvis", "thorax"], "method.w_v": [1.0, 2.0]}})
    assert [(r.scenario.push.link, r.method.w_v) for r in s.runs()] == [
        ("pelvis", 1.0), ("pelvis", 2.0), ("thorax", 1.0), ("thorax", 2.0)]
    s = _design({"type": "one_at_a_time", "factors": {"method.limb": ["auto", "left_foot"]}})
    assert [r.method.limb for r in s.runs()] == ["left_foot", "auto"]  # base first
    for factors in ({"scenario.push.link": [1.0]}, {"method.w_v": ["a"]},
                    {"scenario.duration": ["long"]}):
        with pytest.raises(StudySpecError):
            _design({"type": "full_factorial", "factors": factors})
    with pytest.raises(StudySpecError, match="categorical"):
        _design({"type": "latin_hypercube", "n": 2, "seed": 1,
                 "factors": {"scenario.push.link": ["pelvis"]}})
    with pytest.raises(StudySpecError):  # each name is checked as the run's own value
        _design({"type": "list", "factors": {"method.limb": ["left_toe"]}})


def test_duplicate_points_run_once():
    s = _design({"type": "list", "factors": {"method.w_v": [1.0, 2.0, 1.0]}})
    assert len(s.runs()) == 2 and len({r.key for r in s.runs()}) == 2


def test_latin_hypercube_is_stratified_and_seeded():
    design = {"type": "latin_hypercube", "n": 10, "seed": 7, "factors": {
        "method.w_v": {"low": 0.0, "high": 10.0}, "method.step_time": {"low": 0.1, "high": 0.3}}}
    a, b = _design(design), _design(design)
    assert a.points == b.points and len(a.runs()) == 10
    strata = sorted(int(p["method.w_v"]) for p in a.points)  # one value per unit stratum
    assert strata == list(range(10))
    c = _design({**design, "seed": 8})
    assert c.points != a.points


def test_reference_values():
    s = parse_study({**MINIMAL, "reference": {
        "P": {"value": [-0.5, 1.25, 0.25], "tol": 0.15}, "t_BR": {"value": 0.1, "tol": 0.0}}})
    assert s.reference == {"P": {"value": [-0.5, 1.25, 0.25], "tol": 0.15},
                           "t_BR": {"value": 0.1, "tol": 0.0}}


def test_run_fn_override(monkeypatch):
    from pushrec_cosim.study import DEFAULT_RUN_FN

    monkeypatch.delenv("PUSHREC_RUN_FN", raising=False)
    assert parse_study(MINIMAL).run_fn() == DEFAULT_RUN_FN == "pushrec_cosim.run:run"
    s = parse_study({**MINIMAL, "study": {"name": "m", "run_fn": "a.b:c"}})
    assert s.run_fn() == "a.b:c"
    monkeypatch.setenv("PUSHREC_RUN_FN", "x:y")
    assert s.run_fn() == "x:y"


@pytest.mark.parametrize("name,n", [("times", 36), ("weights", 20), ("impulse", 120)])
def test_shipped_sweeps_load(name, n):
    s = load_study(SWEEPS / f"{name}.toml")
    assert len(s.runs()) == n
    if name == "impulse":
        directions = {r.scenario.push.direction_deg for r in s.runs()}
        assert directions == {0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0}
        assert {r.scenario.push.duration for r in s.runs()} == {0.1}


def test_loading_does_not_import_the_simulator_or_pandas():
    code = ("import sys; from pushrec_cosim.study import load_study; "
            f"load_study({str(SWEEPS / 'times.toml')!r}); "
            "print(sorted(m for m in ('pybullet', 'pandas', 'dask', 'pinocchio') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"


def test_gain_defaults_are_the_controllers():
    """The study file's swing-gain defaults are the controller's own (one value, two places)."""
    from dataclasses import asdict

    from pushrec_cosim.study.schema import Gains
    from pushrec_cosim.wbc.swing import PDGains

    assert Gains().model_dump() == asdict(PDGains())


@pytest.mark.parametrize("link", ["pelvis", "abdomen"])
@pytest.mark.parametrize("table", [3, 4, 5])
def test_push_point_variants_differ_from_the_paper_studies_only_in_the_push_link(table, link):
    paper = SWEEPS.parent / "paper"
    base = load_study(paper / f"table{table}.toml")
    var = load_study(paper / link / f"table{table}.toml")
    assert base.base_run().scenario.push.link == "thorax"
    assert var.base_run().scenario.push.link == link
    push = base.base_run().scenario.push.model_copy(update={"link": link})
    scen = base.base_run().scenario.model_copy(update={"push": push})
    assert base.base_run().model_copy(update={"scenario": scen}) == var.base_run()
    assert var.reference == base.reference


@pytest.mark.parametrize("table", [3, 4, 5])
def test_robustness_studies_are_the_paper_studies_from_five_postures(table):
    paper = SWEEPS.parent / "paper"
    base = load_study(paper / f"table{table}.toml").base_run()
    rob = load_study(SWEEPS.parent / "robustness" / f"table{table}.toml")
    aheads = [r.scenario.initial_com_ahead_m for r in rob.runs()]
    assert aheads == [0.058, 0.059, 0.06, 0.061, 0.062]
    assert base.scenario.initial_com_ahead_m == 0.06
    middle = rob.runs()[2]
    assert middle == base and middle.key == base.key   # the very same run


def test_initial_com_ahead_must_stay_inside_the_sole():
    from pushrec_cosim.errors import StudySpecError

    data = {**MINIMAL, "scenario": {**MINIMAL.get("scenario", {}), "initial_com_ahead_m": 0.3}}
    with pytest.raises(StudySpecError, match="initial_com_ahead_m"):
        parse_study(data)


def test_plant_solver_iterations_default_and_as_a_design_factor():
    s = parse_study(_with(design={"type": "list",
                                  "factors": {"plant.solver_iterations": [20, 100]}}))
    assert parse_study(MINIMAL).base_run().plant.solver_iterations == 20
    assert [r.plant.solver_iterations for r in s.runs()] == [20, 100]


def test_a_boolean_reference_is_kept_as_a_boolean():
    s = parse_study(_with(reference={"recovered": {"value": True, "tol": 0.0}}))
    assert s.reference["recovered"]["value"] is True


@pytest.mark.parametrize("table", [3, 4, 5])
def test_push_robustness_studies_scale_the_tables_push(table):
    import numpy as np

    base = load_study(SWEEPS.parent / "paper" / f"table{table}.toml").base_run()
    rob = load_study(SWEEPS.parent / "robustness" / f"push_table{table}.toml").runs()
    scale = [r.scenario.push.magnitude / base.scenario.push.magnitude for r in rob]
    assert scale == pytest.approx([0.8, 0.9, 0.95, 1.0, 1.05, 1.1, 1.2])
    np.testing.assert_allclose(rob[3].scenario.push.force, base.scenario.push.force, atol=1e-9)
    same = ("link", "onset", "duration")
    assert all(getattr(r.scenario.push, k) == getattr(base.scenario.push, k)
               for r in rob for k in same)
    assert all(r.method == base.method and r.scenario.environment == base.scenario.environment
               for r in rob)
