"""Push recovery of the whole-body VH in closed loop on the plant (paper Section III-B, Fig. 5).

One run, in process: plant (PyBullet) <-> controller (kinetic-energy QP) every control
period, the planner (simple model) at t_BR:

* t_I .. t_BR: the controller minimises E_KCOM and E_KINT (it never knows the push);
* t_BR = t_I + reflex time: the simulation is suspended, the simple model is initialised
  from the plant's COM state and soles in contact, the fall indicator decides and, if a
  support change is needed, the support change algorithm gives P on an environment patch;
  the swing (lift-off at t_BR, touch-down at t_E, sole flat on the patch) goes to the
  controller, which releases the limb's contact at lift-off and adds it at touch-down;
* control goes on until a full stop or the end of the simulated duration; when the VH is
  not stopped one post-step time after touch-down, a successive support change is planned
  from the new state (at most :data:`MAX_SUPPORT_CHANGES` in all): a foot that is off the
  ground is added (contact addition), else the foot with the smaller normal force changes
  its contact (the paper's "body applying minimum contact force").

The sequence at each communication point is the step protocol (:mod:`.protocol`), the
planner and the controller are in :mod:`.roles`; fall and full-stop definitions in
:mod:`.monitor`. A failed QP, an infeasible plan or a diverged plant ends the run with that
reason as its result.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

from pushrec_cosim.config.settings import LIMBS
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.plant.base import Plant
from pushrec_cosim.plant.factory import plant_for_run
from pushrec_cosim.recovery.protocol import (
    RecoveryResult,
    UnitController,
    UnitPlanner,
    run_steps,
)
from pushrec_cosim.recovery.roles import ControllerUnit, PlannerUnit

if TYPE_CHECKING:
    from pushrec_cosim.config.run import ResolvedRun

__all__ = ["RecoveryResult", "run_recovery"]


def run_recovery(run: ResolvedRun, *, stop_early: bool = False,
                 plant: Plant | None = None) -> RecoveryResult:
    """Simulate one run in process. ``stop_early`` ends it at the full stop.

    ``plant``: the plant to run on, set up for ``run`` and left open (e.g. a
    :class:`~pushrec_cosim.plant.fake.FakePlant`, or
    :func:`~pushrec_cosim.plant.factory.plant_for_run` with another engine); default: the
    run's PyBullet plant, closed at the end.
    """
    wall0 = time.perf_counter()
    vh = build_vh()
    planner = UnitPlanner(PlannerUnit(run, vh))
    controller = UnitController(ControllerUnit(run, vh))
    soles = LIMBS   # the contacts logged: the soles and the hands
    own = plant is None
    if plant is None:
        plant = plant_for_run(run, vh)
    try:
        return run_steps(run, plant, planner, controller, soles, stop_early=stop_early,
                         wall0=wall0)
    finally:
        if own:
            plant.close()
