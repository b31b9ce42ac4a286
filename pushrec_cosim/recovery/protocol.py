"""The step protocol of a run: one sequence and its decisions for the three masters.

A run is a fixed-step, Gauss-Seidel sequence at every communication point t (one
controller period h apart; the plant's outputs are its state at t):

1. a fall ends the run (``fall at t=...: <the plant's reason>``);
2. the planner decides for t (at t_BR, and later for successive support changes), given
   the contacts the controller treated as established at the previous step (all soles at
   t = 0) and whether the VH has stopped;
3. the :class:`~.monitor.RunMonitor` observes t; an infeasible plan ends the run;
4. the controller computes the torques for [t, t + h];
5. the :class:`~.log.RunLog` row of t; the end of the duration (or, with ``stop_early``,
   the full stop) ends the run;
6. the plant integrates [t, t + h] with those torques.

A failed QP, a diverged plant (or, through ``failures``, a failed FMU call) ends the run
with its reason as the result. :func:`run_steps` owns this sequence and the result (the
monitor's summary, the log's frame, the planner's records); a master gives it the three
roles: a :class:`PlantRole` (any :class:`~pushrec_cosim.plant.base.Plant`: PyBullet, the
fake plant; or Plant.fmu behind its observe and step), a :class:`PlannerRole` and a
:class:`ControllerRole` (in process: :class:`UnitPlanner`, :class:`UnitController`; FMU
backed: :mod:`pushrec_cosim.cosim.master`).

The libcosim runner (:mod:`pushrec_cosim.cosim.libcosim`) cannot use :func:`run_steps`:
its own engine steps the FMUs, Jacobi type (every unit steps [t, t + h] on the inputs of
t) at h = the physics step (1 ms), not the controller period. It shares the other half,
:class:`RunSession`: the fall decision, the monitor's observation and the infeasible-plan
decision (after every step of h, on the decoded outputs), and the summary.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

from pushrec_cosim.config.settings import FEET
from pushrec_cosim.errors import ControllerQPFailed, PlantDiverged
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.plant.base import PlantObservation, steps_per_period
from pushrec_cosim.recovery.diagnostics import diagnose
from pushrec_cosim.recovery.log import RunLog
from pushrec_cosim.recovery.monitor import RunMonitor
from pushrec_cosim.recovery.roles import (
    ControllerOutput,
    ControllerUnit,
    PlannerOutput,
    PlannerUnit,
)

if TYPE_CHECKING:
    import numpy as np

    from pushrec_cosim.config.run import ResolvedRun

#: Errors that end a run, and how its reason reads (the words the FMUs log, too).
FAILURES: dict[type[Exception], Callable[[Exception], str]] = {
    ControllerQPFailed: lambda exc: f"controller QP failed: {exc}",
    PlantDiverged: lambda exc: f"plant diverged: {exc}",
}


@dataclass
class RecoveryResult:
    """A run's summary (DESIGN.md ``run`` fields), time series and planner decisions."""

    summary: dict
    timeseries: object  # pandas.DataFrame
    plans: list[dict] = field(default_factory=list)


class PlantRole(Protocol):
    """What :func:`run_steps` needs of a plant: observe and step, as a ``Plant`` has them."""

    def observe(self) -> PlantObservation:
        """The plant's state at its current time."""
        ...

    def step(self, tau: np.ndarray, n_steps: int) -> None:
        """Integrate ``n_steps`` physics steps holding the joint torques ``tau`` (N m)."""
        ...


class PlannerRole(Protocol):
    """The planner as :func:`run_steps` calls it (in process or Planner.fmu)."""

    def step(self, obs: PlantObservation, established: frozenset[str],
             stopped: bool) -> PlannerOutput:
        """The planner's state after deciding for ``obs.time_s``.

        ``established``: the contacts the controller treated as established at the previous
        step; ``stopped``: the VH has come to a full stop (cancels successive changes).
        """
        ...

    def records(self) -> list[dict]:
        """The planner's decisions so far, one deterministic record per plan."""
        ...


class ControllerRole(Protocol):
    """The controller as :func:`run_steps` calls it (in process or Controller.fmu)."""

    def step(self, obs: PlantObservation, plan: PlannerOutput) -> ControllerOutput:
        """The torques for [t, t + h] from the plant's state and the planner's output at t."""
        ...


class UnitPlanner:
    """The in-process :class:`PlannerUnit` as the planner role."""

    def __init__(self, unit: PlannerUnit) -> None:
        self.unit = unit

    def step(self, obs: PlantObservation, established: frozenset[str],
             stopped: bool) -> PlannerOutput:
        """Step the unit on ``obs`` (each sole's normal force: its wrench's world z, N)."""
        sole_fz = {lb: float(w[2]) for lb, w in obs.sole_wrench_world.items()}
        return self.unit.step(obs.time_s, obs.q, obs.com_world, obs.com_velocity_world,
                              obs.sole_in_contact, sole_fz, established, stopped)

    def records(self) -> list[dict]:
        """The unit's plan records (:attr:`PlannerUnit.plans`)."""
        return self.unit.plans


class UnitController:
    """The in-process :class:`ControllerUnit` as the controller role."""

    def __init__(self, unit: ControllerUnit) -> None:
        self.unit = unit

    def step(self, obs: PlantObservation, plan: PlannerOutput) -> ControllerOutput:
        """Step the unit on ``obs`` and the plan's command (taken when its id changes)."""
        return self.unit.step(obs.time_s, obs.q, obs.v, obs.sole_in_contact, plan.command,
                              plan.command_id)


class RunSession:
    """The decisions of the protocol and the result, without the stepping."""

    def __init__(self, run: ResolvedRun, soles: tuple[str, ...], *, stop_early: bool = False,
                 time_decimals: int = 2) -> None:
        self.run, self.stop_early, self._decimals = run, stop_early, time_decimals
        self.monitor = RunMonitor(run)
        self.log = RunLog(soles)
        # at the start the feet are established (a hand only after its touch-down)
        self.established: frozenset[str] = frozenset(s for s in soles if s in FEET)

    def fell(self, obs: PlantObservation) -> bool:
        """Step 1: True (the run ended) if the VH has fallen."""
        if obs.fallen:
            self.monitor.end(f"fall at t={obs.time_s:.{self._decimals}f} s: "
                             f"{obs.fall_reason}")
        return obs.fallen

    def planned(self, obs: PlantObservation, plan: PlannerOutput) -> bool:
        """Step 3: observe t; False (the run ended) if the plan is infeasible."""
        self.monitor.observe(obs.time_s, obs.com_world, obs.com_velocity_world, plan)
        if plan.infeasible_reason is not None:
            self.monitor.end(plan.infeasible_reason)
            return False
        return True

    def controlled(self, obs: PlantObservation, out: ControllerOutput) -> bool:
        """Step 5: log t; False (the run ended) at the end of the duration or stop."""
        self.established = out.established
        self.log.append(obs, out.e_kcom_J, out.e_kint_J, out.tau, out.qp_flags)
        return not ((self.stop_early and self.monitor.stopped)
                    or obs.time_s >= self.run.scenario.duration - 1e-9)

    def finish(self, t: float, com, com_vel, wall_s: float) -> dict:
        """The run's summary from its last state (t in s, COM m and m/s, world)."""
        return self.monitor.finish(t, com, com_vel, wall_s)

    def result(self, last: PlantObservation, plans: list[dict], wall_s: float
               ) -> RecoveryResult:
        """The run's result: the summary at ``last``, the log's frame and ``plans``."""
        summary = self.finish(last.time_s, last.com_world, last.com_velocity_world, wall_s)
        frame = self.log.frame()
        summary["diagnostics"] = diagnose(frame, build_vh(), self.log.limbs,
                                          self.run.environment().contact_patches())
        return RecoveryResult(summary, frame, plans)


def run_steps(run: ResolvedRun, plant: PlantRole, planner: PlannerRole,
              controller: ControllerRole, soles: tuple[str, ...], *,
              stop_early: bool = False,
              failures: Mapping[type[Exception], Callable[[Exception], str]] | None = None,
              wall0: float | None = None) -> RecoveryResult:
    """One run on the protocol (module docstring).

    ``failures`` adds ending errors to :data:`FAILURES`; ``wall0``: the
    ``time.perf_counter()`` the wall time counts from.
    """
    wall0 = time.perf_counter() if wall0 is None else wall0
    ending = {**FAILURES, **(failures or {})}
    n_sub = steps_per_period(run.method.controller_period, run.plant.time_step)
    session = RunSession(run, soles, stop_early=stop_early)
    obs = plant.observe()
    try:
        while not session.fell(obs):
            plan = planner.step(obs, session.established, session.monitor.stopped)
            if not session.planned(obs, plan):
                break
            out = controller.step(obs, plan)
            if not session.controlled(obs, out):
                break
            plant.step(out.tau, n_sub)
            obs = plant.observe()
    except tuple(ending) as exc:
        reason = next(f for cls, f in ending.items() if isinstance(exc, cls))(exc)
        session.monitor.end(reason)
    return session.result(obs, planner.records(), time.perf_counter() - wall0)
