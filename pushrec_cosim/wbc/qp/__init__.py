"""The whole-body QP of one control step: build (matrices) separately from solve.

Variables ``x = (vdot, lambda, s)``: ``vdot`` (nv,) the generalised acceleration (the
paper's T-dot, Pinocchio ordering), ``lambda`` (16 per established contact) the friction
pyramid ray intensities of :mod:`pushrec_cosim.wbc.contacts` and ``s`` (one per soft
joint-limit bound, often none) the joint-limit slacks. The joint torques are eliminated
with the actuated rows of the dynamics (1) (``F = F_contact``):

    tau = M_a vdot + h_a - (J^T G)_a lambda,

so the problem is

    min  w_v E_KCOM(T+) + w_w E_KINT(T+) + s w_t |J_s vdot + Jdot_s v - a_des|^2_W
         + eps_a/2 |vdot|^2 + eps_f/2 |lambda|^2 + rho/2 |s|^2,   T+ = v + h_E vdot
    s.t. M_u vdot + h_u = (J^T G)_u lambda              (6 floating-base rows of (1))
         J_c vdot + Jdot_c v = -k_c J_c v               (established contacts, 6 each)
         tau_min <= tau(vdot, lambda) <= tau_max        (torque bounds)
         n_i . f_i(lambda) >= f_min                     (established contacts)
         vdot_min <= vdot_joints (+- s) <= vdot_max     (joint limits, see below)
         lambda >= 0, s >= 0                            (cones, COP in the soles)

``W = diag(1, 1, 1, r, r, r)`` weighs rotation errors (``r = rotation_weight``). The
regularisation ``eps_a`` (1/s^2 scaled, see ``QPWeights``) makes the Hessian positive
definite when ``w_v`` or ``w_w`` is zero and ``eps_f`` picks the smallest corner forces
among those giving the same wrench; both are small enough not to change the motion
(checked in the tests).

Measures beyond the paper's formulation (each off with its default argument here; the
controller's defaults in :class:`~pushrec_cosim.wbc.controller.ControllerParams` turn
them on, see there for the reasons):

* energy horizon ``h_E`` (``QPWeights.energy_horizon_s``; default ``dt``): the energies
  are evaluated at ``v + h_E vdot``;
* contact velocity gain ``k_c`` (``contact_velocity_gain``; default 0, the paper's zero
  acceleration ``J_c vdot + Jdot_c v = 0``);
* minimum normal force ``f_min`` (``min_normal_force_N``; default 0, unilateral only),
  one inequality row per contact after the torque rows;
* COP margin: the corners of :class:`SupportSurface` moved inwards (``cop_margin_m``);
* friction margin: the controller gives :class:`SupportSurface` a fraction of the
  surface's ``mu`` (``ControllerParams.friction_fraction``);
* soft joint limits and the joint-speed damper ``JointLimits.velocity_max`` (below).

Joint limits: ``q + h v + h^2/2 vdot`` stays in ``[q_min, q_max]`` (``h`` = dt times
``JointLimits.horizon_steps``) and, as a velocity-acceleration barrier, the speed towards
a limit after the step stays below ``sqrt(2 a_b d)`` (``d`` the distance left to the
limit, ``a_b = JointLimits.braking_accel``: off by default, ``None`` for ``accel_cap``; a
joint approaching its limit is slowed early enough to stop there with the braking the
bound may ask for;
the position horizon alone does not see a fast joint until its bound saturates at the cap,
too late to stop it); the resulting bounds are capped at ``accel_cap`` towards
the inside of the range so that a joint already beyond its limit is not asked for an
infeasible deceleration. A bound is *soft* when it is tight (a lower bound above
``-soft_accel_threshold`` or an upper bound below ``+soft_accel_threshold``: the joint is
close to, moving towards, or beyond its limit): it becomes an inequality row
``vdot_j + sigma_j s_j`` in the bounds with a slack ``s_j >= 0`` (``sigma_j = +1`` at a
lower, ``-1`` at an upper bound) penalised by ``slack_weight / 2 s_j^2``, so that joint
limits can never make the QP infeasible; far bounds stay simple (hard) bounds. The
slacks used are reported in :attr:`QPResult.joint_limit_slack`.

The joint-limit slack goes to the tight bound of each soft joint (where both bounds are
tight, the tighter one; the other stays hard).

**Relaxed problem.** When this problem is infeasible the controller solves
:func:`~pushrec_cosim.wbc.qp.relax.build_relaxed_qp` instead: the same step with the
floating-base dynamics, the torque bounds and the friction pyramids hard and, as a
documented hierarchy of exact penalties, the joint limits, the COP margin, the minimum
normal force and the contact-acceleration condition soft (see :mod:`.relax`). It always
has a solution, so that ``ControllerQPFailed`` means a broken state (non-finite data) or
a solver failure.

Modules: :mod:`.problem` (weights, limits, :class:`QPProblem`, :class:`QPResult`, cost
terms, residuals), :mod:`.formulate` (:func:`build_qp`), :mod:`.relax` (the relaxed problem),
:mod:`.solvers` (:class:`QPSolver` over DAQP, proxsuite, Clarabel). Every public name is
re-exported here.

The cost is divided by ``dt^2`` inside the solver (same minimiser, better conditioned); the
reported cost terms are in joules.
"""

from pushrec_cosim.wbc.qp.formulate import build_qp, joint_limit_bounds
from pushrec_cosim.wbc.qp.problem import (
    JointLimits,
    QPProblem,
    QPResult,
    QPWeights,
    RelaxedLayout,
    SwingTask,
    cost_terms,
    residuals,
)
from pushrec_cosim.wbc.qp.relax import QPRelaxation, build_relaxed_qp
from pushrec_cosim.wbc.qp.solvers import DEFAULT_SOLVER, SOLVERS, QPSolver, installed_solvers

__all__ = [
    "DEFAULT_SOLVER", "SOLVERS", "JointLimits", "QPProblem", "QPRelaxation", "QPResult",
    "QPSolver", "QPWeights", "RelaxedLayout", "SwingTask", "build_qp", "build_relaxed_qp",
    "cost_terms", "installed_solvers", "joint_limit_bounds", "residuals",
]
