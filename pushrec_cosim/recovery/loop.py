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

The sequence at each communication point and the units are in :mod:`.units`; fall and
full-stop definitions in :mod:`.monitor`. A failed QP, an infeasible plan or a diverged
plant ends the run with that reason as its result.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from pushrec_cosim.config.run import ResolvedRun
from pushrec_cosim.errors import ControllerQPFailed, PlantDiverged
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.plant import PushSpec, PyBulletPlant, steps_per_period
from pushrec_cosim.recovery.log import RunLog
from pushrec_cosim.recovery.monitor import RunMonitor
from pushrec_cosim.recovery.units import ControllerUnit, PlannerUnit


@dataclass
class RecoveryResult:
    """A run's summary (DESIGN.md ``run`` fields), time series and planner decisions."""

    summary: dict
    timeseries: object  # pandas.DataFrame
    plans: list[dict] = field(default_factory=list)


def run_recovery(run: ResolvedRun, *, stop_early: bool = False) -> RecoveryResult:
    """Simulate one run in process. ``stop_early`` ends it at the full stop."""
    wall0 = time.perf_counter()
    vh = build_vh()
    n_sub = steps_per_period(run.method.controller_period, run.plant.time_step)
    planner, controller = PlannerUnit(run, vh), ControllerUnit(run, vh)
    monitor = RunMonitor(run)
    log = RunLog(tuple(vh.sole_frames))
    push = run.scenario.push
    established: frozenset[str] = frozenset(vh.sole_frames)
    with PyBulletPlant(run.environment(), vh, time_step_s=run.plant.time_step,
                       solver_iterations=run.plant.solver_iterations,
                       initial_posture=run.scenario.initial_posture,
                       initial_com_ahead_m=run.scenario.initial_com_ahead_m) as plant:
        plant.set_push(PushSpec(push.link, tuple(push.force), push.onset, push.duration))
        obs = plant.observe()
        try:
            while True:
                t = obs.time_s
                if obs.fallen:
                    monitor.end(f"fall at t={t:.2f} s: {obs.fall_reason}")
                    break
                sole_fz = {lb: float(w[2]) for lb, w in obs.sole_wrench_world.items()}
                plan = planner.step(t, obs.q, obs.com_world, obs.com_velocity_world,
                                    obs.sole_in_contact, sole_fz, established,
                                    monitor.stopped)
                monitor.observe(t, obs.com_world, obs.com_velocity_world, plan)
                if plan.infeasible_reason is not None:
                    monitor.end(plan.infeasible_reason)
                    break
                out = controller.step(t, obs.q, obs.v, obs.sole_in_contact, plan.command,
                                      plan.command_id)
                established = out.established
                log.append(obs, out.e_kcom_J, out.e_kint_J, out.tau)
                if (stop_early and monitor.stopped) or t >= run.scenario.duration - 1e-9:
                    break
                plant.step(out.tau, n_sub)
                obs = plant.observe()
        except ControllerQPFailed as exc:
            monitor.end(f"controller QP failed: {exc}")
        except PlantDiverged as exc:
            monitor.end(f"plant diverged: {exc}")
    summary = monitor.finish(obs.time_s, obs.com_world, obs.com_velocity_world,
                             time.perf_counter() - wall0)
    return RecoveryResult(summary, log.frame(), planner.plans)
