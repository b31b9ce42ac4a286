"""The FMPy master: one run through Plant.fmu, Controller.fmu and Planner.fmu.

Fixed step, communication step h = the controller period, Gauss-Seidel: the step
protocol of the in-process loop (:mod:`pushrec_cosim.recovery.protocol`), so that both
give the same trajectories, with FMU-backed roles:

* :class:`FMUPlanner`: Planner inputs <- Plant (q, COM state, contacts, sole fz),
  Controller (established contacts of the previous step; all soles at t = 0) and the
  monitor (``stopped``); ``Planner.doStep(t, h)``; its outputs are the decisions for t;
* :class:`FMUController`: Controller inputs <- Plant (q, v, contacts) and Planner (the
  command); ``Controller.doStep(t, h)``; its outputs are the torques for [t, t + h];
* :class:`FMUPlant` (the :class:`~pushrec_cosim.plant.base.Plant` interface): Plant
  inputs <- Controller (tau, through the wiring); ``Plant.doStep(t, h)`` integrates to
  t + h. Or, given ``plant=``, an in-process plant in place of Plant.fmu
  (:class:`PublishedPlant`: its observations are written to the Plant's outputs that
  feed the two other FMUs), e.g. the fake plant of the tests; or, given
  ``plant_engine=``, Plant.fmu's parameter of that name (the simulator inside the FMU).

Values cross through the ctypes batches of :mod:`.exchange` and are decoded by
:mod:`.codec`. Any FMI call that does not return OK (or Warning) raises
:class:`~pushrec_cosim.errors.FMUCallError` (FMU, function, status, time) inside the loop;
the run ends there and is recorded as failed with the FMU's logged reason (``controller
QP failed: ...``, ``plant diverged: ...``, as the in-process loop words it) or the error
(:func:`.fmi.failure_reason`).
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pushrec_cosim.config.settings import FEET
from pushrec_cosim.cosim.codec import (
    decode_controller_output,
    decode_observation,
    decode_planner_output,
    encode_observation,
)
from pushrec_cosim.cosim.exchange import Exchange
from pushrec_cosim.cosim.fmi import FMUInstance, failure_reason
from pushrec_cosim.cosim.interface import SOLES
from pushrec_cosim.errors import FMUCallError
from pushrec_cosim.plant.base import Plant, PlantObservation
from pushrec_cosim.recovery.protocol import RecoveryResult, run_steps
from pushrec_cosim.recovery.roles import ControllerOutput, PlannerOutput

if TYPE_CHECKING:
    from pushrec_cosim.config.run import ResolvedRun


class FMUPlant:
    """Plant.fmu behind the Plant interface (observe / step, one period per step)."""

    def __init__(self, unit: FMUInstance, ex: Exchange, run: ResolvedRun) -> None:
        self.unit, self.ex = unit, ex
        self.h, self.n_sub, self.dt = (run.method.controller_period,
                                       run.plant.steps_per_period, run.plant.time_step)
        self.k = 0  # periods done

    def observe(self) -> PlantObservation:
        """The Plant's outputs at its own clock (steps done x physics step, s)."""
        t = (self.k * self.n_sub) * self.dt  # the plant's own clock (step count x step)
        obs = decode_observation(self.ex.read("Plant"), t)
        if obs.fallen:
            self.unit.t = t
            obs = dataclasses.replace(obs, fall_reason=self.unit.get_string("fall_reason"))
        return obs

    def step(self, tau: np.ndarray, n_steps: int) -> None:
        """One period; ``tau`` (the Controller's outputs) arrives through the wiring."""
        assert n_steps == self.n_sub, (n_steps, self.n_sub)
        t = (self.k * self.n_sub) * self.dt
        self.unit.t = t
        self.ex.feed("Plant")
        self.unit.c_call("fmi2DoStep", t, self.h, 1)
        self.k += 1


class PublishedPlant:
    """An in-process plant in place of Plant.fmu.

    Each observation is also written to the Plant's outputs in the exchange, which the
    wiring feeds to the two FMUs.
    """

    def __init__(self, plant: Plant, ex: Exchange) -> None:
        self.plant, self.ex = plant, ex

    def observe(self) -> PlantObservation:
        """The plant's observation, published as the Plant's outputs."""
        obs = self.plant.observe()
        self.ex.values["Plant"].store(encode_observation(obs))
        return obs

    def step(self, tau: np.ndarray, n_steps: int) -> None:
        """Step the plant ``n_steps`` physics steps with the torques ``tau`` (N m)."""
        self.plant.step(tau, n_steps)


class FMUPlanner:
    """Planner.fmu as the planner role (``established`` arrives through the wiring)."""

    def __init__(self, unit: FMUInstance, ex: Exchange, h: float) -> None:
        self.unit, self.ex, self.h = unit, ex, h
        self.out = PlannerOutput()

    def step(self, obs: PlantObservation, established: frozenset[str],
             stopped: bool) -> PlannerOutput:
        """Planner.doStep at ``obs.time_s`` (its inputs through the wiring, and ``stopped``).

        The returned output is decoded into the same object every step; the String
        ``infeasible_reason`` is read only when the plan is infeasible.
        """
        t = obs.time_s
        self.unit.t = t
        self.ex.feed("Planner", {"stopped": stopped})
        self.unit.c_call("fmi2DoStep", t, self.h, 1)
        o = decode_planner_output(self.ex.read("Planner"), self.out)
        if o.infeasible_reason is not None:
            o.infeasible_reason = self.unit.get_string("infeasible_reason")
        return o

    def records(self) -> list[dict]:
        """The Planner's ``plans_json`` decoded; [] if it cannot be read (a failed FMU)."""
        try:
            text = self.unit.get_string("plans_json")
        except FMUCallError:
            return []
        return json.loads(text) if text else []


class FMUController:
    """Controller.fmu as the controller role (the command arrives through the wiring)."""

    def __init__(self, unit: FMUInstance, ex: Exchange, h: float) -> None:
        self.unit, self.ex, self.h = unit, ex, h

    def step(self, obs: PlantObservation, plan: PlannerOutput) -> ControllerOutput:
        """Controller.doStep at ``obs.time_s``; its inputs arrive through the wiring."""
        t = obs.time_s
        self.unit.t = t
        self.ex.feed("Controller")
        self.unit.c_call("fmi2DoStep", t, self.h, 1)
        return decode_controller_output(self.ex.read("Controller"))


def run_fmu(run: ResolvedRun, *, fmu_dir: Path | str | None = None,
            stop_early: bool = False, plant: Plant | None = None,
            plant_engine: str | None = None) -> RecoveryResult:
    """Simulate one run through the FMUs (see the module docstring).

    ``fmu_dir`` holds Plant.fmu, Controller.fmu, Planner.fmu (default: built once into a
    cache, see :func:`pushrec_cosim.cosim.fmu_build.ensure_fmus`). ``plant``: an
    in-process plant set up for ``run`` in place of Plant.fmu (left open);
    ``plant_engine``: Plant.fmu's parameter (:mod:`pushrec_cosim.plant.factory`). Bad FMU
    files raise :class:`~pushrec_cosim.errors.StudySpecError` before the run; a failing FMU
    call during the run is a result (``fall_reason``), not an exception.
    """
    from pushrec_cosim.cosim.fmu_build import ensure_fmus

    wall0 = time.perf_counter()
    folder = ensure_fmus(fmu_dir)
    h = run.method.controller_period
    units: dict[str, FMUInstance] = {}
    try:
        names = ("Plant", "Controller", "Planner") if plant is None else ("Controller", "Planner")
        for name in names:
            units[name] = FMUInstance(name, folder / f"{name}.fmu")
        ex = Exchange(units)
        run_json = run.to_json()
        for u in units.values():
            u.call("setupExperiment", startTime=0.0)
            u.call("enterInitializationMode")
            u.call("setString", [u.vr["run_json"]], [run_json])
            if u.name == "Plant" and plant_engine is not None:
                u.call("setString", [u.vr["plant_engine"]], [plant_engine])
            u.call("exitInitializationMode")
        ex.values["Controller"].update({f"{s}_established": s in FEET for s in SOLES})
        plant_role = (FMUPlant(units["Plant"], ex, run) if plant is None
                      else PublishedPlant(plant, ex))
        return run_steps(run, plant_role, FMUPlanner(units["Planner"], ex, h),
                         FMUController(units["Controller"], ex, h), SOLES,
                         stop_early=stop_early, failures={FMUCallError: failure_reason},
                         wall0=wall0)
    finally:
        for u in units.values():
            u.close()
