"""The step protocol on the fake plant: each way a run ends, fast (no physics)."""

from pathlib import Path

import numpy as np
import pytest

from pushrec_cosim.errors import ControllerQPFailed
from pushrec_cosim.plant.factory import parse_engine, plant_for_run
from pushrec_cosim.plant.fake import FakePlant
from pushrec_cosim.recovery import run_recovery
from pushrec_cosim.recovery.protocol import run_steps
from pushrec_cosim.recovery.roles import ControllerOutput, PlannerOutput
from pushrec_cosim.study import load_study

REPO = Path(__file__).resolve().parents[2]
SOLES = ("left_foot", "right_foot")
Q0 = np.r_[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, np.zeros(39)]


def _run(duration=1.0):
    run = load_study(REPO / "studies/paper/table4.toml").base_run()  # push 0 .. 0.1 s
    return run.model_copy(update={"scenario": run.scenario.model_copy(
        update={"duration": duration})})


class Planner:
    """Scripted planner role: no command; infeasible from ``infeasible_at``."""

    def __init__(self, infeasible_at=None):
        self.infeasible_at, self.out, self.calls = infeasible_at, PlannerOutput(), []

    def step(self, obs, established, stopped):
        self.calls.append((obs.time_s, established, stopped))
        if self.infeasible_at is not None and obs.time_s >= self.infeasible_at - 1e-9:
            self.out.infeasible_reason = "planner infeasible: no stabilising P"
        return self.out

    def records(self):
        return [{"t_s": 0.1}]


class Controller:
    """Scripted controller role: tau = t; drops the left foot at 0.2 s; QP fails at
    ``fail_at``."""

    def __init__(self, fail_at=None):
        self.fail_at = fail_at

    def step(self, obs, plan):
        t = obs.time_s
        if self.fail_at is not None and t >= self.fail_at - 1e-9:
            raise ControllerQPFailed("infeasible", time_s=t)
        established = frozenset(SOLES[1:] if t >= 0.2 - 1e-9 else SOLES)
        return ControllerOutput(np.full(39, t), established, 1.0, 2.0, {})


def _steps(plant, planner=None, controller=None, **kw):
    run = _run(kw.pop("duration", 1.0))
    return run_steps(run, plant, planner or Planner(), controller or Controller(), SOLES,
                     **kw)


def test_a_full_stop_is_a_recovery_and_the_run_goes_to_its_duration():
    plant = FakePlant(Q0, com_velocity_world=(0.0, 0.3, 0.0), decay_time_s=0.05)
    res = _steps(plant)
    s = res.summary
    assert s["recovered"] and s["fall_reason"] is None and s["outcome"] == "recovered"
    # slow (< 0.05 m/s) from the push end (0.1 s) on, held 0.5 s
    assert s["time_to_stop_s"] == pytest.approx(0.1)
    assert res.timeseries["t [s]"].iloc[-1] == pytest.approx(1.0)
    assert len(res.timeseries) == 101 and res.plans == [{"t_s": 0.1}]
    assert s["com_vel_after_push"][1] == pytest.approx(0.3 * np.exp(-2.0))
    # every period: the plant holds the controller's torques for 10 steps of 1 ms
    assert len(plant.taus) == 100 and plant.steps == 1000
    assert plant.taus[5] == pytest.approx(np.full(39, 0.05))


def test_stop_early_ends_at_the_full_stop():
    plant = FakePlant(Q0, com_velocity_world=(0.0, 0.3, 0.0), decay_time_s=0.05)
    res = _steps(plant, stop_early=True)
    assert res.summary["recovered"]
    assert res.timeseries["t [s]"].iloc[-1] == pytest.approx(0.6)


def test_no_full_stop_within_the_duration():
    res = _steps(FakePlant(Q0, com_velocity_world=(0.0, 0.3, 0.0)), duration=0.5)
    assert not res.summary["recovered"]
    assert res.summary["fall_reason"].startswith("no full stop within 0.5 s (COM speed 0.300")
    assert res.summary["final_com"][1] == pytest.approx(0.15)
    assert res.summary["outcome"] == "not_stopped"


def test_a_fall_ends_the_run_with_its_reason():
    res = _steps(FakePlant(Q0, fall_at_s=0.3, fall_reason="pelvis below 0.6 m"))
    assert not res.summary["recovered"]
    assert res.summary["fall_reason"] == "fall at t=0.30 s: pelvis below 0.6 m"
    assert res.summary["outcome"] == "fell"
    assert res.timeseries["t [s]"].iloc[-1] == pytest.approx(0.29)  # t = 0.3 is not logged


def test_an_infeasible_plan_ends_the_run():
    res = _steps(FakePlant(Q0), Planner(infeasible_at=0.1))
    assert res.summary["fall_reason"] == "planner infeasible: no stabilising P"
    assert res.summary["outcome"] == "infeasible"
    assert res.timeseries["t [s]"].iloc[-1] == pytest.approx(0.09)
    assert not res.summary["recovered"]


def test_a_diverged_plant_ends_the_run():
    res = _steps(FakePlant(Q0, diverge_at_s=0.2))
    assert res.summary["fall_reason"] == \
        "plant diverged: plant state diverged at t=0.200 s (scripted)"
    assert res.summary["outcome"] == "diverged"  # never a fall
    assert res.timeseries["t [s]"].iloc[-1] == pytest.approx(0.19)
    assert res.summary["final_com"] is not None  # the last state observed


def test_a_failed_qp_ends_the_run():
    res = _steps(FakePlant(Q0), controller=Controller(fail_at=0.25))
    assert res.summary["fall_reason"] == "controller QP failed: t=0.250 s: infeasible"
    assert res.summary["outcome"] == "controller_failed"
    assert res.timeseries["t [s]"].iloc[-1] == pytest.approx(0.24)


def test_the_planner_gets_the_previous_established_contacts_and_the_stop():
    plant = FakePlant(Q0, com_velocity_world=(0.0, 0.3, 0.0), decay_time_s=0.05)
    planner = Planner()
    _steps(plant, planner)
    t, established, stopped = zip(*planner.calls, strict=True)
    assert established[0] == frozenset(SOLES)  # all soles at t = 0
    i = int(np.argmin(np.abs(np.array(t) - 0.21)))
    assert established[i] == frozenset({"right_foot"})  # the controller's at 0.2 s
    assert not stopped[int(np.argmin(np.abs(np.array(t) - 0.59)))]
    assert stopped[int(np.argmin(np.abs(np.array(t) - 0.61)))]


def test_the_inprocess_loop_runs_the_real_units_on_an_injected_fake_plant():
    run = _run(0.8)
    plant = plant_for_run(run, engine="fake")
    res = run_recovery(run, plant=plant)
    s = res.summary
    assert s["recovered"] and not s["support_change"]  # standing still: no step planned
    assert s["time_to_stop_s"] == pytest.approx(0.1)
    assert [p["t_s"] for p in res.plans] == [pytest.approx(0.1)]  # planned once, at t_BR
    assert len(plant.taus) == 80 and np.all(np.isfinite(plant.taus))


def test_engine_specs():
    assert parse_engine("pybullet") == ("pybullet", {})
    assert parse_engine('{"engine": "fake", "fall_at_s": 0.3}') == ("fake", {"fall_at_s": 0.3})
    with pytest.raises(ValueError, match="unknown plant engine 'mujoco'"):
        parse_engine("mujoco")
