"""A fully resolved run: every parameter a run function needs, nothing left to default.

:class:`ResolvedRun` is frozen and JSON-serialisable (``to_json`` / ``from_json``), so it
crosses process and machine boundaries as is. Its :attr:`~ResolvedRun.key` is the first 16
hex digits of the sha256 of its canonical JSON (sorted keys, no spaces, shortest float
repr) with the result format and the numerics' code version: two runs with the same
parameters share a key, whatever study they come from, and a change of the code that
computes runs changes every key. The
environment is embedded (``scenario.environment_spec``, the TOML mapping), so a worker does
not need the file and editing an environment changes the keys of the runs that use it.
"""

from __future__ import annotations

import hashlib
import json
from functools import cached_property
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from pushrec_cosim.config import defaults as D
from pushrec_cosim.config.settings import ControllerSettings, Gains, StrictSpec
from pushrec_cosim.config.versions import RESULT_FORMAT, numerics_version

__all__ = ["ControllerSettings", "Gains", "ResolvedMethod", "ResolvedPlant", "ResolvedPush",
           "ResolvedRun", "ResolvedScenario", "StrictSpec", "canonical_json"]


def canonical_json(obj: Any) -> str:
    """Compact JSON with sorted keys and no NaN, the same text for equal objects (hashed)."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=True,
                      allow_nan=False)


class _Resolved(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class ResolvedPush(_Resolved):
    """The push of a resolved run: link, force and its timing, every value explicit."""

    link: str
    force: tuple[float, float, float] = Field(description="N, world frame")
    magnitude: float = Field(description="|force|, N")
    direction_deg: float = Field(description="azimuth of the horizontal force from +y, CCW")
    onset: float = Field(description="s, t_I")
    duration: float = Field(description="s, t_B - t_I")

    @property
    def impulse_Ns(self) -> float:
        """|force| x duration, N s."""
        return self.magnitude * self.duration


class ResolvedScenario(_Resolved):
    """The scenario of a resolved run: environment, initial posture, duration and push."""

    environment: str = Field(description="the environment's name ([environment].name)")
    environment_spec: dict[str, Any] = Field(description="the environment TOML mapping")
    initial_posture: str
    initial_com_ahead_m: float = Field(description="m, the standing posture's COM ahead of "
                                       "the ankle axis")
    duration: float = Field(description="s simulated")
    push: ResolvedPush


class ResolvedMethod(_Resolved):
    """The method of a resolved run: Table II times and weights, gains and controller settings."""

    reflex_time: float
    step_time: float
    post_step_time: float = Field(description="s, as given in the study")
    h_pst: int
    w_v: float
    w_omega: float
    w_t: float
    gains: Gains
    controller: ControllerSettings
    controller_period: float
    reaction: Literal["contact_change", "contact_addition"]
    limb: str
    horizon_rounding: str
    max_steps: int = Field(default=D.MAX_STEPS, description="support changes commanded in "
                           "one run at most, re-planning included")
    replan_period: float = Field(default=D.REPLAN_PERIOD_S, description="s, how often the "
                                 "fall indicator checks the measured state when no step is "
                                 "under way (0: never; plans only at t_BR and after a step)")
    max_failed_plans: int = Field(default=D.MAX_FAILED_PLANS, description="successive "
                                  "plans that found no P in one run at most; then the body "
                                  "brakes on its contacts without re-planning")
    planner_step: float = Field(description="s, one planner horizon step on the controller "
                                "clock: planner_step_periods x controller_period")
    planner_step_periods: int
    effective_post_step_time: float = Field(description="s, h_pst x planner_step")


class ResolvedPlant(_Resolved):
    """The plant of a resolved run: physics step, solver iterations, steps per period."""

    time_step: float = Field(description="s")
    solver_iterations: int = Field(description="contact solver iterations per physics step")
    self_collision: bool = Field(default=D.PLANT_SELF_COLLISION,
                                 description="collisions between the VH's non-adjacent links")
    tissue_stiffness: float = Field(default=D.PLANT_TISSUE_STIFFNESS_N_M,
                                    description="N/m, soft-tissue contact (0: rigid)")
    tissue_damping: float = Field(default=D.PLANT_TISSUE_DAMPING_N_S_M, description="N s/m")
    muscle_max_speed: float = Field(default=D.PLANT_MUSCLE_MAX_SPEED_RAD_S,
                                    description="rad/s, Hill's force-velocity relation (0: off)")
    muscle_curvature: float = Field(default=D.PLANT_MUSCLE_CURVATURE, description="Hill's a/F0")
    steps_per_period: int = Field(description="plant steps per controller period")


class ResolvedRun(_Resolved):
    """Scenario + method + plant step after applying one design point to the base study."""

    scenario: ResolvedScenario
    method: ResolvedMethod
    plant: ResolvedPlant

    @cached_property
    def key(self) -> str:
        """First 16 hex digits of a sha256 identifying the run's results.

        The hash is of the canonical JSON of the parameters, the result format and the
        numerics' code version (:mod:`.versions`).
        """
        payload = {"format": RESULT_FORMAT, "numerics": numerics_version(),
                   "run": self.to_dict()}
        return hashlib.sha256(canonical_json(payload).encode()).hexdigest()[:16]

    def to_dict(self) -> dict[str, Any]:
        """The parameters as a JSON-compatible mapping."""
        return self.model_dump(mode="json")

    def to_json(self) -> str:
        """The parameters as canonical JSON (:func:`canonical_json`)."""
        return canonical_json(self.to_dict())

    @classmethod
    def from_json(cls, text: str) -> ResolvedRun:
        """The run of :meth:`to_json`'s text (validated)."""
        return cls.model_validate_json(text)

    def environment(self):
        """The :class:`~pushrec_cosim.model.environment.Environment` of this run."""
        from pushrec_cosim.model.environment import parse_environment

        return parse_environment(self.scenario.environment_spec,
                                 file=f"<{self.scenario.environment}>")

    def get(self, dotted: str) -> Any:
        """A parameter by dotted key (``"method.step_time"``)."""
        x: Any = self.to_dict()
        for part in dotted.split("."):
            x = x[part]
        return x

    def flat(self) -> dict[str, Any]:
        """Scalar parameters as ``{dotted key: value}`` (the environment spec left out)."""
        out: dict[str, Any] = {}
        _flatten(self.to_dict(), "", out)
        return out


def _flatten(d: dict[str, Any], prefix: str, out: dict[str, Any]) -> None:
    for k, v in d.items():
        key = f"{prefix}{k}"
        if k == "environment_spec":
            continue
        if isinstance(v, dict):
            _flatten(v, key + ".", out)
        else:
            out[key] = v
