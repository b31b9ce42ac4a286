"""Closed loop in the PyBullet plant (env1) through a plain in-process loop.

The controller sees only the plant's observation (q, v, sole contacts); it never knows the
push. Control period 0.01 s (the paper's), torques zero-order held over 10 plant steps.
"""

import numpy as np
import pytest

from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.model.hand import HANDS, palm_frame_name
from pushrec_cosim.model.pinocchio_model import load_pinocchio
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.wbc import (
    ControllerParams,
    JointLimits,
    SupportChangeCommand,
    WholeBodyController,
)

PERIOD_S = 0.01


@pytest.fixture(scope="module")
def vh_setup():
    vh = build_vh()
    model, _ = load_pinocchio(vh)
    return vh, model


def _run(vh_setup, duration_s, push=None, command=None, on_step=None):
    from pushrec_cosim.plant import PyBulletPlant
    from pushrec_cosim.plant.base import PushSpec

    vh, model = vh_setup
    limits = JointLimits(vh.lower_rad, vh.upper_rad, vh.effort_Nm)
    ctrl = WholeBodyController(model, vh.sole_frames, ControllerParams(period_s=PERIOD_S),
                               limits, palm_frames={h: palm_frame_name(h) for h in HANDS})
    plant = PyBulletPlant(load_environment("env1"), vh, time_step_s=1e-3)
    plant.reset()
    if push is not None:
        plant.set_push(PushSpec(link="pelvis", force_world_N=push, onset_s=0.0,
                                duration_s=0.1))
    n = round(PERIOD_S / plant.time_step_s)
    obs = plant.observe()
    if command is not None:
        ctrl.set_command(command(ctrl, obs))
    log = []
    try:
        while obs.time_s < duration_s - 1e-9:
            out = ctrl.step(obs.time_s, obs.q, obs.v, obs.sole_in_contact)
            plant.step(out.tau, n)
            obs = plant.observe()
            log.append((obs.time_s, obs.com_world.copy(), obs.com_velocity_world.copy()))
            if push is not None and obs.time_s > 0.02:
                assert all(obs.sole_in_contact[f] for f in vh.sole_frames), \
                    f"a foot left at t={obs.time_s}"
            if on_step is not None:
                on_step(ctrl, obs)
            assert not obs.fallen, f"fell at t={obs.time_s:.2f} s: {obs.fall_reason}"
    finally:
        plant.close()
    return log


@pytest.mark.slow
def test_standing_without_push(vh_setup):
    log = _run(vh_setup, 5.0)
    com0 = log[0][1]
    drift = max(np.linalg.norm(c - com0) for _, c, _ in log)
    assert drift < 0.01


@pytest.mark.slow
def test_push_absorbed_without_step_and_full_stop(vh_setup):
    log = _run(vh_setup, 3.0, push=(0.0, 150.0, 0.0))
    speeds = np.array([np.linalg.norm(v) for _, _, v in log])
    times = np.array([t for t, _, _ in log])
    # the push does move the VH (max COM speed ~0.02 m/s: the QP answers within one period
    # with ground forces that cancel most of the 15 N s), then it stops
    assert speeds.max() > 0.005
    stopped = np.flatnonzero(speeds >= 0.05)
    t_stop = times[stopped[-1] + 1] if stopped.size else times[0]
    assert t_stop < 1.0
    assert np.all(speeds[times > t_stop] < 0.05)   # a full stop, and it stays stopped


@pytest.mark.slow
def test_swing_reaches_target_and_lands_flat(vh_setup):
    step_time_s, lift_off_s = 0.2, 0.1
    state = {}

    def command(ctrl, obs):
        start = ctrl.dynamics.compute(obs.q, obs.v).frames["left_sole"].position_world
        state["target"] = start + np.array([0.0, 0.3, 0.0])
        return SupportChangeCommand("left_foot", tuple(state["target"]), (0.0, 0.0, 1.0),
                                    lift_off_s=lift_off_s, step_time_s=step_time_s, mu=0.8)

    def on_step(ctrl, obs):
        if "landed" not in state and ctrl._landed:
            fs = ctrl.dynamics.compute(obs.q, obs.v).frames["left_sole"]
            state["landed"] = (obs.time_s, fs.position_world.copy(), fs.rotation_world.copy())

    # no push: with the COM between the feet the VH tips left once on the right foot, so
    # the run stops shortly after the touch-down
    _run(vh_setup, lift_off_s + step_time_s + 0.1, command=command, on_step=on_step)
    assert "landed" in state, "the swing foot never touched down"
    t, pos, rot = state["landed"]
    assert abs(t - (lift_off_s + step_time_s)) <= 0.03
    assert np.linalg.norm(pos - state["target"]) < 0.02
    tilt = np.degrees(np.arccos(np.clip(rot[2, 2], -1, 1)))
    assert tilt < 2.0
