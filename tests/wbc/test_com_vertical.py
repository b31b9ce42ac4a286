"""The COM's vertical damper (``com_vertical_weight``): the z row of the COM task on the
contact forces, consistent with the dynamics, off by default (the paper's QP unchanged)."""

import numpy as np
import pinocchio as pin
import pytest
from helpers.qp_checks import perturbed_state, position_limits

from pushrec_cosim.config.constants import GRAVITY_WORLD_MPS2
from pushrec_cosim.wbc.com_task import com_vertical
from pushrec_cosim.wbc.contacts import SupportSurface
from pushrec_cosim.wbc.controller import ControllerParams, WholeBodyController
from pushrec_cosim.wbc.qp import ComTask, QPSolver, QPWeights, build_qp, residuals

DT = 0.01


def _solve(test_model, com_task, seed=0):
    q, v, terms = perturbed_state(test_model, np.random.default_rng(seed), 0.05)
    frames = test_model.sole_frames
    contacts = {k: (frames[k], SupportSurface()) for k in sorted(frames)}
    problem = build_qp(terms, v, q[7:], time_s=0.0, dt=DT, contacts=contacts,
                       limits=position_limits(test_model.model), weights=QPWeights(),
                       com_task=com_task)
    res = QPSolver("daqp").solve(problem)
    assert max(residuals(problem, np.concatenate([res.vdot, res.lam])).values()) <= 1e-6
    force = sum(w[:3] for w in res.wrenches.values())
    return problem, res, terms, q, v, force / terms.mass_kg + np.asarray(GRAVITY_WORLD_MPS2)


@pytest.mark.parametrize("seed", range(3))
def test_a_heavy_vertical_task_gets_its_vertical_com_acceleration(test_model, seed):
    a_des = np.array([0.0, 0.0, -1.5])
    _, res, terms, q, v, a_com = _solve(test_model, ComTask(a_des, 0.0, weight_z=100.0), seed)
    assert a_com[2] == pytest.approx(-1.5, abs=0.02)
    data = test_model.model.createData()   # Pinocchio's COM kinematics agree
    pin.centerOfMass(test_model.model, data, q, v, res.vdot)
    assert data.acom[0] == pytest.approx(a_com, abs=1e-6)


def test_both_parts_together_get_all_three_components(test_model):
    a_des = np.array([0.4, -0.3, 0.8])
    *_, a_com = _solve(test_model, ComTask(a_des, weight=100.0, weight_z=100.0))
    assert a_com == pytest.approx(a_des, abs=0.03)


def test_the_vertical_part_moves_the_vertical_com_acceleration_towards_its_target(test_model):
    a_free = _solve(test_model, None)[-1]
    a_des = np.array([0.0, 0.0, a_free[2] + 2.0])
    weak = _solve(test_model, ComTask(a_des, 0.0, weight_z=0.01))[-1]
    strong = _solve(test_model, ComTask(a_des, 0.0, weight_z=1.0))[-1]
    assert abs(a_free[2] - a_des[2]) > abs(weak[2] - a_des[2]) > abs(strong[2] - a_des[2])


def test_the_objective_counts_the_vertical_part(test_model):
    problem, res, *_ = _solve(test_model, ComTask(np.array([0.4, -0.3, 0.5]), 2.0, 3.0))
    x = np.concatenate([res.vdot, res.lam])
    assert res.com_centring > 0.0
    assert res.objective == pytest.approx(0.5 * x @ problem.H @ x + problem.g @ x + problem.c,
                                          rel=1e-9, abs=1e-9)


def test_the_controller_damps_the_vertical_com_speed_on_the_feet_only(test_model):
    model, frames = test_model.model, test_model.sole_frames
    q = test_model.q_standing.copy()
    v = np.zeros(model.nv)
    v[2] = -0.4   # the pelvis (and the COM) sinking
    off = WholeBodyController(model, frames, ControllerParams())
    on = WholeBodyController(model, frames, ControllerParams(com_vertical_weight=0.5,
                                                             com_vertical_kd=8.0))
    terms = on.dynamics.compute(q, v)
    contacts = {k: (f, SupportSurface()) for k, f in frames.items()}
    assert com_vertical(off.params, terms, contacts, None) is None   # the default: off
    assert com_vertical(on.params, terms, {}, None) is None   # no foot in contact
    task = com_vertical(on.params, terms, contacts, None)
    vz = float(terms.com_velocity_world[2])
    assert vz < -0.3
    assert task.a_des_world == pytest.approx([0.0, 0.0, -8.0 * vz])
    assert (task.weight, task.weight_z) == (0.0, 0.5)
    centring = ComTask(np.array([0.2, -0.1, 0.0]), weight=1.0)
    both = com_vertical(on.params, terms, contacts, centring)
    assert both.a_des_world == pytest.approx([0.2, -0.1, -8.0 * vz])
    assert (both.weight, both.weight_z) == (1.0, 0.5)
