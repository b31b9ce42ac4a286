"""The post-step COM-centring task: on the contact forces, consistent with the dynamics, off
by default (the paper's QP unchanged)."""

import numpy as np
import pinocchio as pin
import pytest
from helpers.qp_checks import perturbed_state, position_limits

from pushrec_cosim.config.constants import GRAVITY_WORLD_MPS2
from pushrec_cosim.wbc.com_task import com_centring
from pushrec_cosim.wbc.contacts import SupportSurface
from pushrec_cosim.wbc.controller import ControllerParams, WholeBodyController
from pushrec_cosim.wbc.qp import ComTask, QPSolver, QPWeights, build_qp, residuals

DT = 0.01


def _build(test_model, com_task, seed=0):
    q, v, terms = perturbed_state(test_model, np.random.default_rng(seed), 0.05)
    frames = test_model.sole_frames
    contacts = {k: (frames[k], SupportSurface()) for k in sorted(frames)}
    limits = position_limits(test_model.model)
    problem = build_qp(terms, v, q[7:], time_s=0.0, dt=DT, contacts=contacts, limits=limits,
                       weights=QPWeights(), com_task=com_task)
    return problem, terms, q, v


@pytest.mark.parametrize("seed", range(3))
def test_a_heavy_task_gets_its_com_acceleration_within_the_dynamics(test_model, seed):
    a_des = np.array([0.4, -0.3, 5.0])  # z is ignored
    problem, terms, q, v = _build(test_model, ComTask(a_des, weight=100.0), seed)
    res = QPSolver("daqp").solve(problem)
    r = residuals(problem, np.concatenate([res.vdot, res.lam]))
    assert max(r.values()) <= 1e-6
    force = sum(w[:3] for w in res.wrenches.values())
    a_com = force / terms.mass_kg + np.asarray(GRAVITY_WORLD_MPS2)
    assert a_com[:2] == pytest.approx(a_des[:2], abs=0.02)
    # the same acceleration from the generalised one (Pinocchio's COM kinematics)
    data = test_model.model.createData()
    pin.centerOfMass(test_model.model, data, q, v, res.vdot)
    assert data.acom[0] == pytest.approx(a_com, abs=1e-6)


def test_without_weight_the_qp_is_the_papers(test_model):
    with_task = _build(test_model, ComTask(np.array([1.0, 1.0, 0.0]), weight=0.0))[0]
    without = _build(test_model, None)[0]
    assert np.array_equal(with_task.H, without.H) and np.array_equal(with_task.g, without.g)
    assert with_task.c == without.c


def test_the_controller_pulls_the_com_towards_the_soles_centre(test_model):
    model = test_model.model
    frames = test_model.sole_frames
    q = test_model.q_standing.copy()
    v = np.zeros(model.nv)
    off = WholeBodyController(model, frames, ControllerParams(com_centring_weight=0.0))
    on = WholeBodyController(model, frames, ControllerParams())
    terms = on.dynamics.compute(q, v)
    contacts = {k: (f, SupportSurface()) for k, f in frames.items()}
    off._landed = True
    assert com_centring(off.params, terms, contacts, off._landed) is None  # without weight
    # before a step: the paper's cost
    assert com_centring(on.params, terms, contacts, on._landed) is None
    on._landed = True  # the stance after a step
    task = com_centring(on.params, terms, contacts, on._landed)
    centre = np.mean([terms.frames[f].position_world
                      + terms.frames[f].rotation_world @ np.array([0.0, 0.06, 0.0])
                      for f in frames.values()], axis=0)
    assert task.a_des_world[:2] == pytest.approx(9.0 * (centre - terms.com_world)[:2])
    assert task.a_des_world[2] == 0.0 and task.weight == 1.0


def test_the_objective_counts_the_task(test_model):
    """QPResult.objective is the QP's own cost, the task's term included."""
    problem = _build(test_model, ComTask(np.array([0.4, -0.3, 0.0]), weight=2.0))[0]
    res = QPSolver("daqp").solve(problem)
    x = np.concatenate([res.vdot, res.lam])
    own = 0.5 * x @ problem.H @ x + problem.g @ x + problem.c
    assert res.com_centring > 0.0
    assert res.objective == pytest.approx(own, rel=1e-9, abs=1e-9)
