"""The whole-body QP of one control step: build (matrices) separately from solve.

Variables ``x = (vdot, lambda, s)``: the generalised acceleration (the paper's T-dot,
Pinocchio order), the friction-pyramid ray intensities of :mod:`pushrec_cosim.wbc.contacts`
(16 per established contact) and the soft joint-limit slacks. The torques are eliminated
with the actuated rows of the dynamics (1), ``tau = M_a vdot + h_a - (J^T G)_a lambda``:

    min  w_v E_KCOM(T+) + w_w E_KINT(T+) + s w_t |J_s vdot + Jdot_s v - a_des|^2_W
         + eps_a/2 |vdot|^2 + eps_f/2 |lambda|^2 + rho/2 |s|^2,   T+ = v + h_E vdot
    s.t. M_u vdot + h_u = (J^T G)_u lambda              (6 floating-base rows of (1))
         J_c vdot + Jdot_c v = -k_c J_c v               (established contacts, 6 each)
         tau_min <= tau(vdot, lambda) <= tau_max        (torque bounds)
         n_i . f_i(lambda) >= f_min                     (established contacts)
         vdot_min <= vdot_joints (+- s) <= vdot_max     (joint limits, soft when tight)
         lambda >= 0, s >= 0                            (cones, COP in the soles)

``W = diag(1, 1, 1, r, r, r)`` weighs rotation errors; the small regularisations make the
Hessian positive definite and pick the smallest corner forces (checked not to change the
motion). The cost is divided by ``dt^2`` inside the solver; reported terms are in joules.
Beyond the paper (each off with its default argument here, on with the controller's
defaults): the energy horizon ``h_E``, the contact velocity gain ``k_c``, the minimum
normal force ``f_min``, the COP and friction margins, soft joint limits and a joint-speed
damper (:class:`JointLimits`). When the problem is infeasible the controller solves
:func:`build_relaxed_qp` (:mod:`.relax`). The joint-limit bounds and the reasons for each
measure: ``docs/controller.md``.

Modules: :mod:`.problem` (weights, limits, :class:`QPProblem`, :class:`QPResult`, cost
terms), :mod:`.formulate` (:func:`build_qp`), :mod:`.relax`, :mod:`.solvers`
(:class:`QPSolver` over DAQP, proxsuite, Clarabel). Every public name is re-exported here.
"""

from pushrec_cosim.wbc.qp.formulate import build_qp, joint_limit_bounds
from pushrec_cosim.wbc.qp.problem import (
    ComTask,
    JointLimits,
    PostureTask,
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
    "DEFAULT_SOLVER", "SOLVERS", "ComTask", "JointLimits", "PostureTask", "QPProblem",
    "QPRelaxation", "QPResult", "QPSolver", "QPWeights", "RelaxedLayout", "SwingTask", "build_qp",
    "build_relaxed_qp",
    "cost_terms", "installed_solvers", "joint_limit_bounds", "residuals",
]
