"""The plant of a run: PyBullet (the default) or the fake plant, by an engine spec.

``engine`` is ``"pybullet"``, ``"fake"``, or a JSON object ``{"engine": "fake", ...}``
whose other fields are :class:`~pushrec_cosim.plant.fake.FakePlant` keyword arguments
(``com_velocity_world``, ``decay_time_s``, ``fall_at_s``, ``diverge_at_s``...). The
in-process loop and the Plant FMU (its ``plant_engine`` parameter) build their plant here.
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Any

from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.plant.base import Plant, PushSpec

if TYPE_CHECKING:
    from pushrec_cosim.config.run import ResolvedRun

ENGINES = ("pybullet", "fake")


def parse_engine(engine: str) -> tuple[str, dict[str, Any]]:
    """``(name, options)`` of an engine spec (see the module docstring)."""
    text = (engine or "pybullet").strip()
    options: dict[str, Any] = {}
    if text.startswith("{"):
        try:
            options = dict(json.loads(text))
        except ValueError as exc:
            raise StudySpecError(f"not a JSON object: {exc}", key="plant_engine") from None
        text = str(options.pop("engine", "fake"))
    if text not in ENGINES:
        raise StudySpecError(f"unknown plant engine {text!r}", key="plant_engine",
                             fix=f"use one of: {', '.join(ENGINES)}")
    if options and text != "fake":
        raise StudySpecError(f"{text} takes no options", key="plant_engine")
    return text, options


def plant_for_run(run: ResolvedRun, vh=None, engine: str = "pybullet") -> Plant:
    """A plant set up for ``run`` (initial posture, plant step, push), not yet stepped."""
    from pushrec_cosim.model.posture import initial_configuration
    from pushrec_cosim.model.vh import build_vh

    name, options = parse_engine(engine)
    vh = vh or build_vh()
    sc, push = run.scenario, run.scenario.push
    plant: Plant
    if name == "pybullet":
        from pushrec_cosim.plant.pybullet_plant import PyBulletPlant

        plant = PyBulletPlant(run.environment(), vh, time_step_s=run.plant.time_step,
                              solver_iterations=run.plant.solver_iterations,
                              self_collision=run.plant.self_collision,
                              tissue_stiffness_N_m=run.plant.tissue_stiffness,
                              tissue_damping_N_s_m=run.plant.tissue_damping,
                              muscle_max_speed_rad_s=run.plant.muscle_max_speed,
                              muscle_curvature=run.plant.muscle_curvature,
                              initial_posture=sc.initial_posture,
                              initial_com_ahead_m=sc.initial_com_ahead_m, visual_shapes=False)
    else:
        import pinocchio as pin

        from pushrec_cosim.model.pinocchio_model import load_pinocchio
        from pushrec_cosim.plant.fake import FakePlant

        q = initial_configuration(vh, sc.initial_posture, sc.initial_com_ahead_m)
        model, data = load_pinocchio(vh)
        com = pin.centerOfMass(model, data, q).copy()
        try:
            plant = FakePlant(q, time_step_s=run.plant.time_step, com_world=com,
                              mass_kg=vh.mass_kg, soles=tuple(vh.sole_frames), **options)
        except TypeError as exc:
            raise StudySpecError(str(exc), key="plant_engine") from None
    plant.set_push(PushSpec(push.link, push.force, push.onset, push.duration))
    return plant
