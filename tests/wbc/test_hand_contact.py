"""A hand contact in the whole-body QP: the palm's own wrench cone, the dynamics to 1e-6."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers.qp_checks import assert_solution_satisfies_the_dynamics

from pushrec_cosim.model.hand import palm_rectangle_local
from pushrec_cosim.model.pinocchio_model import load_pinocchio
from pushrec_cosim.model.posture import initial_configuration
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.wbc import ControllerParams, SupportChangeCommand, WholeBodyController
from pushrec_cosim.wbc.contacts import SupportSurface
from pushrec_cosim.wbc.dynamics import DynamicsComputer
from pushrec_cosim.wbc.qp import (
    SOLVERS,
    JointLimits,
    QPSolver,
    QPWeights,
    build_qp,
    installed_solvers,
)

DT = 0.01
MU_HAND = 0.33       # env3's wall (0.6) times the friction fraction (0.55)
MARGIN_M = 0.02      # the controller's COP margin
F_MIN_N = 50.0
FRAMES = {"left_foot": "left_sole", "right_foot": "right_sole", "right_hand": "right_palm"}
#: right arm poses (degrees): the palm flat on a wall to the right (normal -x), and on a
#: level top in front (normal up)
POSES = {"wall": {"right_shoulder_abduction": 60.0, "right_wrist_flexion": 60.0},
         "level": {"right_shoulder_flexion": 90.0, "right_shoulder_rotation": -90.0}}


@pytest.fixture(scope="module")
def vh_model():
    vh = build_vh()
    model, _ = load_pinocchio(vh)
    return vh, model


def _q(vh, pose: str) -> np.ndarray:
    q = initial_configuration(vh, "standing", None)
    for name, deg in POSES[pose].items():
        q[7 + vh.joint_index(name)] = np.radians(deg)
    return q


def _problem(vh, model, pose: str, seed: int):
    rng = np.random.default_rng(seed)
    q = _q(vh, pose)
    q[7:] += rng.normal(scale=0.01, size=model.nv - 6)
    v = rng.normal(scale=0.1, size=model.nv)
    terms = DynamicsComputer(model, list(FRAMES.values())).compute(q, v)
    palm_z = terms.frames["right_palm"].rotation_world[:, 2]
    normal = (-1.0, 0.0, 0.0) if pose == "wall" else tuple(float(x) for x in palm_z)
    ground = SupportSurface((0.0, 0.0, 1.0), 0.44, MARGIN_M)
    contacts = {"left_foot": ("left_sole", ground), "right_foot": ("right_sole", ground),
                "right_hand": ("right_palm", SupportSurface(normal, MU_HAND, MARGIN_M,
                                                            "palm"))}
    limits = JointLimits(q_min=vh.lower_rad, q_max=vh.upper_rad, tau_max=vh.effort_Nm)
    problem = build_qp(terms, v, q[7:], time_s=0.0, dt=DT, contacts=contacts, limits=limits,
                       weights=QPWeights(energy_horizon_s=0.02, reg_force=1e-8),
                       contact_velocity_gain=10.0, min_normal_force_N=F_MIN_N)
    return problem, terms, np.asarray(normal)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("pose", sorted(POSES))
@pytest.mark.parametrize("seed", range(3))
def test_hand_contact_satisfies_the_dynamics_and_its_cone(vh_model, solver, pose, seed):
    if solver not in installed_solvers():
        pytest.skip(f"QP solver {solver} is not installed")
    vh, model = vh_model
    problem, terms, n = _problem(vh, model, pose, seed)
    res = QPSolver(solver).solve(problem)
    # the rows, and the floating-base dynamics (1) with the torques and three wrenches
    assert_solution_satisfies_the_dynamics(problem, terms, res)
    palm = terms.frames["right_palm"]
    assert np.abs(palm.jacobian @ res.vdot + palm.drift + 10.0 * palm.twist_world).max() <= 1e-6
    # the hand's force in its cone (the inscribed pyramid: mu cos(pi/4) bounds each
    # tangent component), at least the minimum normal force
    force, torque = res.wrenches["right_hand"][:3], res.wrenches["right_hand"][3:]
    fn = force @ n
    assert fn >= F_MIN_N - 1e-6
    assert np.linalg.norm(force - fn * n) <= MU_HAND * fn + 1e-6
    # the COP in the palm less the margin (corners in the palm plane, about its origin)
    ns = palm.rotation_world[:, 2]
    cop = palm.rotation_world.T @ (np.cross(ns, torque) / (ns @ force))
    half = np.abs(palm_rectangle_local()).max(axis=0) - MARGIN_M
    assert np.all(np.abs(cop[:2]) <= half + 1e-6)
    assert res.lam.min() >= -1e-6


def test_a_hand_is_established_only_after_its_own_touch_down(vh_model):
    """A touching hand without a command is not a contact; after its command it is one,
    with the palm's patch and the command's surface."""
    vh, model = vh_model
    ctrl = WholeBodyController(model, vh.sole_frames, ControllerParams(),
                               palm_frames={"right_hand": "right_palm"})
    q = _q(vh, "wall")
    v = np.zeros(model.nv)
    touching = {"left_foot": True, "right_foot": True, "right_hand": True}
    out = ctrl.step(0.0, q, v, touching)
    assert out.contacts == ("left_foot", "right_foot") and not out.tracking
    # the controller computes the frames it reads: the palms only once a hand is in use
    assert set(out.terms.frames) == {"left_sole", "right_sole"}
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    p = data.oMf[model.getFrameId("right_palm")].translation
    ctrl.set_command(SupportChangeCommand("right_hand", tuple(p), (-1.0, 0.0, 0.0), 0.01, 0.2,
                                          0.6))
    out = ctrl.step(0.02, q, v, {**touching, "right_hand": False})
    assert out.contacts == ("left_foot", "right_foot") and out.tracking
    assert set(out.terms.frames) == {"left_sole", "right_sole", "right_palm"}
    out = ctrl.step(0.2, q, v, touching)    # past 80 % of the step time, touching
    assert out.contacts == ("left_foot", "right_foot", "right_hand") and not out.tracking
    ctrl.set_command(None)            # no command: the held hand's palm is still read
    out = ctrl.step(0.21, q, v, touching)
    assert "right_hand" in out.contacts and "right_palm" in out.terms.frames
    surface = ctrl.surfaces["right_hand"]
    assert surface.patch == "palm" and surface.normal_world == (-1.0, 0.0, 0.0)
    assert surface.mu == pytest.approx(0.6 * ControllerParams().friction_fraction)
    assert out.result.wrenches["right_hand"][0] <= -ControllerParams().min_normal_force_N + 1e-6


def test_a_hand_touches_down_at_its_first_touch_and_its_wrist_is_tracked(vh_model):
    """A foot waits for 80 % of the step; a hand lands at its first touch. While it swings
    the QP's tracking term has one more row: the wrist flexion at its desired acceleration
    (minimum jerk from the lift-off angle to the target over the first 35 % of the step)."""
    from pushrec_cosim.model import hand

    vh, model = vh_model
    ctrl = WholeBodyController(model, vh.sole_frames, ControllerParams(),
                               palm_frames={"right_hand": "right_palm"})
    q = _q(vh, "wall")
    v = np.zeros(model.nv)
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    p = data.oMf[model.getFrameId("right_palm")].translation
    ctrl.set_command(SupportChangeCommand("right_hand", tuple(p + [-0.05, 0.0, 0.0]),
                                          (-1.0, 0.0, 0.0), 0.0, 0.2, 0.6))
    feet = {"left_foot": True, "right_foot": True}
    out = ctrl.step(0.0, q, v, {**feet, "right_hand": False})
    assert out.tracking
    k = ctrl.wrists.index["right_hand"]
    js, r, wd = _last_track(ctrl, q, v, feet)
    assert js.shape[0] == 7 and js[6, 6 + k] == 1.0 and np.count_nonzero(js[6]) == 1
    # the wall pose's wrist (60 deg) is below the target (70 deg): accelerate it up
    assert r[6] < 0.0
    # a wrist at rest at the target is asked for nothing
    q2 = q.copy()
    q2[7 + k] = np.radians(hand.WRIST_FLEXION_TARGET_DEG)
    ctrl.set_command(ctrl.command)
    ctrl.step(0.0, q2, v, {**feet, "right_hand": False})
    assert _last_track(ctrl, q2, v, feet)[1][6] == pytest.approx(0.0, abs=1e-9)
    ctrl.set_command(ctrl.command)
    ctrl.step(0.0, q, v, {**feet, "right_hand": False})
    assert wd[6] == pytest.approx(wd[3])                     # weighed like a rotation
    out = ctrl.step(0.02, q, v, {**feet, "right_hand": True})   # 10 % of the step
    assert "right_hand" in out.contacts and not out.tracking
    assert hand.WRIST_FLEXION_TARGET_DEG > hand.WRIST_FLEXION_MIN_DEG


def _last_track(ctrl, q, v, feet):
    """The tracking rows of the QP the controller builds now (its swing still on)."""
    from pushrec_cosim.wbc.qp import build_qp

    terms = ctrl.dynamics.compute(q, v)
    contacts, swing = ctrl._contact_set(0.0, {**feet, "right_hand": False}, terms, q, v)
    problem = build_qp(terms, v, q[7:], time_s=0.0, dt=DT, contacts=contacts,
                       limits=ctrl.limits, weights=ctrl._weights(), swing=swing)
    return problem.track
