"""The run monitor: full stop, support change record, end reasons and the summary."""

from pathlib import Path

import numpy as np
import pytest

from pushrec_cosim.recovery.monitor import STOP_HOLD_S, RunMonitor
from pushrec_cosim.recovery.roles import PlannerOutput
from pushrec_cosim.wbc import SupportChangeCommand

REPO = Path(__file__).resolve().parents[2]
H = 0.01
COM = np.array([0.0, 0.0, 0.9])


@pytest.fixture(scope="module")
def run():
    from pushrec_cosim.study import load_study

    return load_study(REPO / "studies/paper/table4.toml").base_run()  # push 0 .. 0.1 s


def _feed(monitor, speeds, plan=None, t0=0.0):
    plan = plan or PlannerOutput()
    for k, v in enumerate(speeds):
        monitor.observe(t0 + k * H, COM, np.array([0.0, v, 0.0]), plan)
    return plan


def test_a_full_stop_is_held_from_the_push_end(run):
    m = RunMonitor(run)
    _feed(m, [0.0] * 61)  # slow all along, but armed only from t_B = 0.1 s
    assert m.stopped
    assert m.summary["time_to_stop_s"] == pytest.approx(0.1)  # window start - t_I


def test_a_fast_sample_restarts_the_window(run):
    m = RunMonitor(run)
    speeds = [0.0] * 30 + [0.2] + [0.0] * 49
    _feed(m, speeds)
    assert not m.stopped  # 0.31 .. 0.79 s: shorter than the hold
    _feed(m, [0.0] * 3, t0=0.8)
    assert m.stopped and m.summary["time_to_stop_s"] == pytest.approx(0.31)
    assert STOP_HOLD_S == 0.5


def test_a_commanded_step_arms_the_stop_at_its_touch_down(run):
    m = RunMonitor(run)
    cmd = SupportChangeCommand(limb="left_foot", target_position_world=(-0.1, 0.4, 0.0),
                               target_normal_world=(0.0, 0.0, 1.0), lift_off_s=0.1,
                               step_time_s=0.2, mu=0.8)
    plan = PlannerOutput(command=cmd, command_id=1, swing_limb="left_foot")
    _feed(m, [0.0] * 70, plan)
    assert not m.stopped  # swinging: not armed
    s = m.summary
    assert s["support_change"] and s["limb"] == "left_foot"
    assert s["P"] == [-0.1, 0.4, 0.0] and s["t_E"] == pytest.approx(0.3)
    plan.landed, plan.touchdown_position = True, np.array([-0.1, 0.41, 0.0])
    _feed(m, [0.0] * 51, plan, t0=0.7)
    assert m.stopped and s["time_to_stop_s"] == pytest.approx(0.7)
    assert s["touchdown_position"] == [-0.1, 0.41, 0.0]


def test_the_state_after_the_push_is_recorded_once(run):
    m = RunMonitor(run)
    _feed(m, [0.1 * k for k in range(20)])
    assert m.summary["com_vel_after_push"] == [0.0, pytest.approx(1.0), 0.0]  # t = 0.1


def test_the_first_end_reason_is_kept_and_not_recovered(run):
    m = RunMonitor(run)
    _feed(m, [0.0] * 70)
    m.end(None)
    m.end("fall at t=0.70 s: pelvis below 0.6 m")
    m.end("plant diverged: later")
    s = m.finish(0.7, COM, np.zeros(3), wall_s=0.35)
    assert s["fall_reason"] == "fall at t=0.70 s: pelvis below 0.6 m"
    assert not s["recovered"] and s["final_com"] == [0.0, 0.0, 0.9]
    assert s["real_time_factor"] == pytest.approx(2.0)


def test_no_full_stop_is_a_reason(run):
    m = RunMonitor(run)
    _feed(m, [0.3] * 10)
    s = m.finish(3.0, COM, np.array([0.0, 0.3, 0.0]), wall_s=1.0)
    assert not s["recovered"]
    assert s["fall_reason"] == "no full stop within 3.0 s (COM speed 0.300 m/s)"
