"""The upper body's rest-posture task: a joint-space term of the QP's own cost, on the
trunk, neck and arms only, off by default (the paper's QP unchanged)."""

import numpy as np
import pytest
from helpers.qp_checks import perturbed_state, position_limits

from pushrec_cosim.wbc.contacts import SupportSurface
from pushrec_cosim.wbc.controller import ControllerParams, WholeBodyController
from pushrec_cosim.wbc.qp import PostureTask, QPSolver, QPWeights, build_qp, residuals

DT = 0.01


def _build(test_model, posture_task, seed=0):
    q, v, terms = perturbed_state(test_model, np.random.default_rng(seed), 0.05)
    frames = test_model.sole_frames
    contacts = {k: (frames[k], SupportSurface()) for k in sorted(frames)}
    problem = build_qp(terms, v, q[7:], time_s=0.0, dt=DT, contacts=contacts,
                       limits=position_limits(test_model.model), weights=QPWeights(),
                       posture_task=posture_task)
    return problem, terms, q, v


def _task(na, weight, seed=1):
    rng = np.random.default_rng(seed)
    return PostureTask(a_des=rng.normal(0.0, 2.0, na), weight=np.full(na, weight))


def test_without_weight_the_qp_is_the_papers(test_model):
    na = test_model.model.nv - 6
    with_task = _build(test_model, _task(na, 0.0))[0]
    without = _build(test_model, None)[0]
    assert np.array_equal(with_task.H, without.H) and np.array_equal(with_task.g, without.g)
    assert with_task.c == without.c


@pytest.mark.parametrize("seed", range(2))
def test_a_heavy_task_gets_its_accelerations_within_the_dynamics(test_model, seed):
    """Weighed far above the energies, the free joints reach a_des; dynamics still hold."""
    na = test_model.model.nv - 6
    task = _task(na, 1e3, seed)
    problem = _build(test_model, task, seed)[0]
    res = QPSolver("daqp").solve(problem)
    nv = problem.nv
    x = np.zeros(problem.n)
    x[:nv], x[problem.lam_slice] = res.vdot, res.lam
    assert residuals(problem, x)["equality"] <= 1e-6  # floating-base dynamics, contacts
    # the arms are free of the contacts: they get the task's accelerations (within bounds)
    free = (problem.lb[6:nv] < task.a_des) & (task.a_des < problem.ub[6:nv])
    err = np.abs(res.vdot[6:] - task.a_des)
    assert np.median(err[free]) < 0.05 * np.median(np.abs(task.a_des[free]))


def test_the_objective_counts_the_task(test_model):
    """QPResult.objective is the QP's own cost, the task's term included."""
    na = test_model.model.nv - 6
    problem = _build(test_model, _task(na, 0.01))[0]
    res = QPSolver("daqp").solve(problem)
    x = np.zeros(problem.n)
    x[:problem.nv], x[problem.lam_slice] = res.vdot, res.lam
    own = 0.5 * x @ problem.H @ x + problem.g @ x + problem.c
    e = res.vdot[6:] - problem.posture[0]
    assert res.posture == pytest.approx(float(problem.posture[1] @ (e * e)), rel=1e-12)
    assert res.posture > 0.0
    assert res.objective == pytest.approx(own, rel=1e-9, abs=1e-9)


def test_the_controller_pulls_the_upper_body_to_its_first_posture(test_model):
    model = test_model.model
    frames = test_model.sole_frames
    q0 = test_model.q_standing.copy()
    v = np.zeros(model.nv)
    off = WholeBodyController(model, frames, ControllerParams())
    on = WholeBodyController(model, frames, ControllerParams(posture_weight=0.5))
    terms = on.dynamics.compute(q0, v)
    contacts = {k: (f, SupportSurface()) for k, f in frames.items()}
    assert off._posture(terms, contacts, None, q0, v) is None  # off by default
    assert on._posture(terms, contacts, None, q0, v) is not None  # the rest posture: q0
    q = q0.copy()
    q[7:] += 0.1
    task = on._posture(terms, contacts, None, q, v)
    names = [model.names[j] for j in range(2, model.njoints)]
    legs = np.array([any(k in n for k in ("hip", "knee", "ankle")) for n in names])
    assert np.all(task.weight[legs] == 0.0) and np.all(task.weight[~legs] > 0.0)
    he = ControllerParams().energy_horizon_s
    # the speed aimed at: 2 1/s x -0.1 rad, from rest (v = 0), within the energy horizon
    assert task.a_des == pytest.approx(np.full(model.nv - 6, -0.2 / he))
    m_jj = np.diag(terms.M)[6:]
    assert task.weight[~legs] == pytest.approx(0.5 * 0.5 * he * he * m_jj[~legs])
    # a hand on a surface: its arm is the hand's, not the posture's
    if "left_hand" in on._arm_joints:
        held = on._posture(terms, {**contacts, "left_hand": None}, None, q, v)
        assert np.all(held.weight[on._arm_joints["left_hand"]] == 0.0)
        assert np.count_nonzero(held.weight) < np.count_nonzero(task.weight)
