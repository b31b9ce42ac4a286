"""Cross-field rules, and the resolution of a validated run spec into a :class:`ResolvedRun`.

Rules (each error names the file and the dotted key):

* ``scenario.environment`` names a shipped environment or a TOML file (a relative path is
  taken from the study file's folder) that is valid and that the VH can start standing in
  (:func:`pushrec_cosim.model.start_state.check_start_state`); the environment's own error
  (its file, key and fix) is reported under this key.
* ``method.controller_period`` is a whole multiple of ``plant.time_step``.
* the planner step ``post_step_time / h_pst`` is put on the controller clock by
  ``method.horizon_rounding`` (``nearest``, ``floor``, ``ceil``; ``exact`` requires a whole
  number of periods); it must come to at least one period.
* ``method.reflex_time >= scenario.push.duration`` (the paper's t_BR >= t_B: the support
  change is planned once the push is over).
* the recovery fits in the simulation: ``push.onset + reflex_time + step_time +
  post_step_time <= scenario.duration``.
* ``reaction = "contact_change"`` moves a limb that is in contact: a foot.
* ``scenario.push.link`` is a link of the VH (:func:`push_links`).
* ``w_v + w_omega > 0``.
"""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import Any, Protocol

from pushrec_cosim.config.run import (
    ResolvedMethod,
    ResolvedPlant,
    ResolvedPush,
    ResolvedRun,
    ResolvedScenario,
)
from pushrec_cosim.config.settings import AUTO_LIMB, FEET
from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.study.schema import RunFile

_EPS = 1e-9


class EnvironmentSource(Protocol):
    """What :func:`resolve_run` needs to look environments up (:class:`EnvironmentCache`)."""

    def get(self, name_or_path: str, file: str | None) -> tuple[str, dict[str, Any]]:
        """The environment's name and TOML mapping (``file``: the study, for messages)."""


class EnvironmentCache:
    """Loads each environment once per study (name or path -> (name, TOML mapping))."""

    def __init__(self, study_dir: Path | None) -> None:
        self.study_dir = study_dir
        self._cache: dict[str, tuple[str, dict[str, Any]]] = {}

    def get(self, name_or_path: str, file: str | None) -> tuple[str, dict[str, Any]]:
        """The environment's name and TOML mapping, loaded on first use."""
        if name_or_path not in self._cache:
            self._cache[name_or_path] = self._load(name_or_path, file)
        return self._cache[name_or_path]

    def _load(self, name_or_path: str, file: str | None) -> tuple[str, dict[str, Any]]:
        from pushrec_cosim.model.environment import ENVIRONMENTS_DIR, load_environment
        from pushrec_cosim.spec_errors import path_is, read_toml

        p = Path(name_or_path)
        if self.study_dir is not None and not p.is_absolute() and (p.suffix == ".toml"
                                                                   or "/" in name_or_path):
            p = self.study_dir / p
        target = p if p.suffix == ".toml" or path_is(p) else name_or_path
        try:
            env = load_environment(target)
        except StudySpecError as exc:
            if exc.key is None and "not found" in str(exc):
                shipped = ", ".join(sorted(x.stem for x in ENVIRONMENTS_DIR.glob("*.toml")))
                raise StudySpecError(f"unknown environment {name_or_path!r}", file=file,
                                     key="scenario.environment",
                                     fix=f"use one of: {shipped}, or a TOML path") from None
            if file is None or exc.file == file:
                raise
            # the environment file's own message (its file, key and fix), under the study's
            raise StudySpecError(str(exc), file=file, key="scenario.environment") from None
        assert env.file is not None  # load_environment records the file it read
        return env.name, read_toml(env.file, "environment file")


def resolve_run(spec: RunFile, envs: EnvironmentSource, *, file: str | None) -> ResolvedRun:
    """Check the cross-field rules of ``spec`` and resolve it (see the module docstring)."""
    sc, m, pl = spec.scenario, spec.method, spec.plant
    n_steps = _steps_per_period(m.controller_period, pl.time_step, file)
    periods = _planner_periods(m.post_step_time, m.h_pst, m.controller_period,
                               m.horizon_rounding, file)
    if m.reflex_time + _EPS < sc.push.duration:
        raise StudySpecError(
            f"reflex time {m.reflex_time} s is shorter than the push "
            f"({sc.push.duration} s)", file=file, key="method.reflex_time",
            fix="the method plans once the push is over (t_BR >= t_B): use reflex_time >= "
                "scenario.push.duration")
    t_end = sc.push.onset + m.reflex_time + m.step_time + m.post_step_time
    if t_end > sc.duration + _EPS:
        raise StudySpecError(
            f"the recovery ends at {t_end:g} s (onset + reflex + step + post-step), after "
            f"the simulation ({sc.duration:g} s)", file=file, key="scenario.duration",
            fix=f"use duration >= {t_end:g}")
    if m.reaction == "contact_change" and m.limb not in (*FEET, AUTO_LIMB):
        raise StudySpecError(f"contact_change moves a limb in contact; {m.limb} is not",
                             file=file, key="method.limb",
                             fix="use left_foot, right_foot or auto, or reaction = "
                                 "\"contact_addition\"")
    if m.limb == AUTO_LIMB and m.reaction != "contact_change":
        raise StudySpecError("limb = \"auto\" chooses a contact change among the feet in "
                             "contact", file=file, key="method.limb",
                             fix="use reaction = \"contact_change\" with auto, or name the "
                                 "limb of the contact addition")
    if m.w_v + m.w_omega <= 0.0:
        raise StudySpecError("w_v and w_omega are both 0", file=file, key="method.w_omega",
                             fix="give at least one a positive weight")
    links = push_links()
    if sc.push.link not in links:
        bodies = [x for x in links if not x.endswith("_link")]
        raise StudySpecError(f"the VH has no link {sc.push.link!r}", file=file,
                             key="scenario.push.link",
                             fix="use a link of the VH: " + ", ".join(bodies)
                                 + " (or a joint's *_link)")
    env_name, env_spec = envs.get(sc.environment, file)
    force = sc.push.force_world()
    # A given magnitude stays as given (the norm of the force rebuilt from it and the
    # direction differs in the last digits, which would split a factor's levels).
    magnitude = (float(sc.push.magnitude) if sc.push.magnitude is not None
                 else math.sqrt(sum(f * f for f in force)))
    if sc.push.direction_deg is not None:
        direction = float(sc.push.direction_deg)
    else:
        direction = math.degrees(math.atan2(-force[0], force[1])) if magnitude else 0.0
        direction = round(direction % 360.0, 9)
    step = periods * m.controller_period
    return ResolvedRun(
        scenario=ResolvedScenario(
            environment=env_name, environment_spec=env_spec,
            initial_posture=sc.initial_posture,
            initial_com_ahead_m=sc.initial_com_ahead_m, duration=sc.duration,
            push=ResolvedPush(link=sc.push.link, force=force, magnitude=round(magnitude, 9),
                              direction_deg=direction, onset=sc.push.onset,
                              duration=sc.push.duration)),
        method=ResolvedMethod(
            **m.model_dump(), planner_step=round(step, 12), planner_step_periods=periods,
            effective_post_step_time=round(m.h_pst * step, 12)),
        plant=ResolvedPlant(time_step=pl.time_step, solver_iterations=pl.solver_iterations,
                            self_collision=pl.self_collision,
                            tissue_stiffness=pl.tissue_stiffness,
                            tissue_damping=pl.tissue_damping,
                            muscle_max_speed=pl.muscle_max_speed,
                            muscle_curvature=pl.muscle_curvature,
                            steps_per_period=n_steps))


@functools.cache
def push_links() -> tuple[str, ...]:
    """The links of the VH a push may act on (every link of the generated model)."""
    from pushrec_cosim.model.urdf_builder import build_tree

    return tuple(x.name for x in build_tree().links)


def _steps_per_period(period: float, time_step: float, file: str | None) -> int:
    from pushrec_cosim.plant.base import steps_per_period

    return steps_per_period(period, time_step, key="method.controller_period", file=file)


def _planner_periods(post_step: float, h_pst: int, period: float, rule: str,
                     file: str | None) -> int:
    ratio = post_step / h_pst / period
    nearest = round(ratio)
    whole = abs(ratio - nearest) <= 1e-6
    if rule == "exact" and not whole:
        raise StudySpecError(
            f"post_step_time / h_pst = {post_step / h_pst:g} s is {ratio:.4g} controller "
            f"periods, not a whole number", file=file, key="method.post_step_time",
            fix=f"use post_step_time = {max(nearest, 1) * h_pst * period:g} s or "
                "horizon_rounding = \"nearest\"")
    if whole:
        n = nearest
    else:
        n = {"nearest": round(ratio), "floor": math.floor(ratio),
             "ceil": math.ceil(ratio)}.get(rule, nearest)
    if n < 1:
        raise StudySpecError(
            f"post_step_time / h_pst = {post_step / h_pst:g} s is less than one controller "
            f"period ({period:g} s)", file=file, key="method.post_step_time",
            fix=f"use post_step_time >= {h_pst * period:g} s or a smaller h_pst")
    return int(n)
