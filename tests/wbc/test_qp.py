"""The whole-body QP: constraint residuals, and agreement with a cvxpy reference.

The reference keeps the paper's variables (vdot, tau, F_contact) and the full dynamics (1)
instead of eliminating tau, and writes the cost from the energies directly.
"""

import cvxpy as cp
import numpy as np
import pytest
from helpers.qp_checks import (
    assert_solution_satisfies_the_dynamics,
    perturbed_state,
    position_limits,
)

from pushrec_cosim.wbc.contacts import SupportSurface, pyramid_edges
from pushrec_cosim.wbc.qp import (
    SOLVERS,
    QPSolver,
    QPWeights,
    SwingTask,
    build_qp,
    installed_solvers,
)

DT = 0.01


def _require(solver):
    if solver not in installed_solvers():
        pytest.skip(f"QP solver {solver} is not installed")



def _problem(test_model, seed, swing=False, weights=None):
    weights = weights or QPWeights()
    rng = np.random.default_rng(seed)
    q, v, terms = perturbed_state(test_model, rng, 0.1)
    frames = test_model.sole_frames
    limbs = sorted(frames)
    contacts = {k: (frames[k], SupportSurface()) for k in limbs}
    task = None
    if swing:
        del contacts[limbs[0]]
        task = SwingTask(frame=frames[limbs[0]], a_des=rng.normal(scale=2.0, size=6))
    return build_qp(terms, v, q[7:], time_s=0.0, dt=DT, contacts=contacts,
                    limits=position_limits(test_model.model), weights=weights,
                    swing=task), terms, v


def _reference(problem, terms, v, weights):
    """cvxpy formulation in (vdot, tau, F) with the full dynamics."""
    nv = problem.nv
    a = cp.Variable(nv)
    tau = cp.Variable(nv - 6)
    lam = [cp.Variable(16) for _ in problem.contacts]
    gen = 0
    cons = []
    for i, frame in enumerate(problem.frames):
        fs = terms.frames[frame]
        wrench = problem.G[i] @ lam[i]
        gen = gen + fs.jacobian.T @ wrench
        cons += [fs.jacobian @ a + fs.drift == 0, lam[i] >= 0]
    S = np.vstack([np.zeros((6, nv - 6)), np.eye(nv - 6)])
    cons += [terms.M @ a + terms.h == S @ tau + gen,
             cp.abs(tau) <= problem.u + problem.h_a,
             a[6:] >= problem.lb[6:nv], a[6:] <= problem.ub[6:nv]]
    t_next = v + DT * a
    Mv = terms.M_v
    Mw = (terms.M_w + terms.M_w.T) / 2
    Mw = Mw + 1e-12 * np.eye(nv) * np.abs(Mw).max()  # numerically PSD for cvxpy's check
    cost = (weights.w_v * 0.5 * cp.quad_form(t_next, cp.psd_wrap(Mv))
            + weights.w_omega * 0.5 * cp.quad_form(t_next, cp.psd_wrap(Mw))
            + 0.5 * DT * DT * weights.reg_vdot * cp.sum_squares(a)
            + 0.5 * weights.reg_force * sum(cp.sum_squares(x) for x in lam))
    if problem.track is not None:
        Js, r, Wd = problem.track
        cost = cost + cp.sum_squares(cp.multiply(np.sqrt(Wd), Js @ a + r))
    prob = cp.Problem(cp.Minimize(cost), cons)
    prob.solve(solver=cp.CLARABEL, tol_gap_abs=1e-10, tol_gap_rel=1e-10, tol_feas=1e-10)
    assert prob.status == "optimal"
    return prob.value


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("swing", [False, True])
def test_qp_satisfies_dynamics_and_contacts(test_model, solver, seed, swing):
    _require(solver)
    problem, terms, v = _problem(test_model, seed, swing)
    res = QPSolver(solver).solve(problem)
    # the rows, and the full dynamics (1) with the returned torques and wrenches
    assert_solution_satisfies_the_dynamics(problem, terms, res)
    for k, f in zip(problem.contacts, problem.frames, strict=True):
        fs = terms.frames[f]
        assert np.abs(fs.jacobian @ res.vdot + fs.drift).max() <= 1e-6
        # forces inside the (inscribed) friction cone, COP inside the sole
        force, torque = res.wrenches[k][:3], res.wrenches[k][3:]
        n = np.array([0.0, 0.0, 1.0])
        fn = force @ n
        assert fn >= -1e-6
        if fn < 1.0:
            continue  # unloaded sole: no COP
        assert np.linalg.norm(force - fn * n) <= 0.8 * fn + 1e-6
        ns = fs.rotation_world[:, 2]  # corners lie in the sole plane
        cop_local = fs.rotation_world.T @ (np.cross(ns, torque) / (ns @ force))
        assert -0.045 - 1e-6 <= cop_local[0] <= 0.045 + 1e-6
        assert -0.05 - 1e-6 <= cop_local[1] <= 0.17 + 1e-6
    assert res.lam.min() >= -1e-6
    assert np.all(np.abs(res.tau) <= problem.u + problem.h_a + 1e-6)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("swing", [False, True])
def test_qp_matches_cvxpy_reference(test_model, solver, seed, swing):
    _require(solver)
    weights = QPWeights(w_v=0.5, w_omega=2.0)
    problem, terms, v = _problem(test_model, 10 + seed, swing, weights)
    res = QPSolver(solver).solve(problem)
    ref = _reference(problem, terms, v, weights)
    assert abs(res.objective - ref) <= 1e-6 * abs(ref)


def test_pyramid_edges_on_cone():
    n = np.array([0.0, -0.5, np.sqrt(0.75)])
    e = pyramid_edges(n, 0.8)
    cosines = n @ e
    tangential = np.linalg.norm(e - np.outer(n, cosines), axis=0)
    np.testing.assert_allclose(tangential / cosines, 0.8)


def test_warm_started_solver_reuses_workspace(test_model):
    solver = QPSolver("proxsuite")
    p1, _, _ = _problem(test_model, 0)
    p2, _, _ = _problem(test_model, 1)
    r1 = solver.solve(p1)
    qp = solver._qp
    r2 = solver.solve(p2)
    assert solver._qp is qp
    ref = QPSolver("proxsuite").solve(p2)
    assert abs(r2.objective - ref.objective) <= 1e-6 * abs(ref.objective)
    assert r1.status == r2.status == "solved"
