"""Whole-body controller (pure numerics: Pinocchio + a QP solver; no simulator).

Modules: :mod:`.dynamics` (Pinocchio terms, kinetic-energy split), :mod:`.contacts`
(corner-force friction pyramids), :mod:`.swing` (swing trajectory, PD law),
:mod:`.qp` (build + solve), :mod:`.controller` (the controller object).
"""

from pushrec_cosim.wbc.contacts import SupportSurface
from pushrec_cosim.wbc.controller import (
    ControllerInputError,
    ControllerParams,
    ControlOutput,
    SupportChangeCommand,
    WholeBodyController,
)
from pushrec_cosim.wbc.dynamics import DynamicsComputer, DynamicsTerms, kinetic_energies
from pushrec_cosim.wbc.qp import JointLimits, QPProblem, QPResult, QPSolver, QPWeights, build_qp
from pushrec_cosim.wbc.swing import PDGains, SwingTrajectory

__all__ = [
    "SupportSurface", "ControllerInputError", "ControllerParams", "ControlOutput",
    "SupportChangeCommand", "WholeBodyController", "DynamicsComputer", "DynamicsTerms",
    "kinetic_energies", "JointLimits", "QPProblem", "QPResult", "QPSolver", "QPWeights",
    "build_qp", "PDGains", "SwingTrajectory",
]
