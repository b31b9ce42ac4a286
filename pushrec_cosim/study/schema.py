"""The study file schema: what a study TOML may contain, with units and defaults.

Every table rejects unknown keys; numbers must be finite (``nan``/``inf`` are refused) and
bounded (times <= 60 s, the simulation <= 600 s, forces <= 1e5 N); types are strict (a
string is not a number, ``true`` is not 1). Defaults are the paper's Table II. Times in s,
forces in N, angles in deg, gains in SI. Tables: ``[study]`` (``name`` required,
``description``, ``run_fn``), ``[scenario]`` and ``[scenario.push]`` (required: ``force``
or ``magnitude`` with ``direction_deg``), ``[method]`` with ``[method.gains]`` and
``[method.controller]`` (every controller setting), ``[plant]``, ``[design]`` (optional,
:mod:`pushrec_cosim.study.designs`) and ``[reference]`` (optional: ``<run field> = {
value, tol }``; ``check = false`` shows a published value without checking it). Every key
with its unit, default and meaning: ``docs/studies.md``; cross-field rules:
:mod:`pushrec_cosim.study.resolve`.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    Discriminator,
    Field,
    Tag,
    model_validator,
)

from pushrec_cosim.config import defaults as D
from pushrec_cosim.config.settings import (
    AUTO_LIMB,
    LIMBS,
    ControllerSettings,
    Gains,
    PlantSettings,
    StrictSpec,
)
from pushrec_cosim.model.body_geometry import SOLE_HEEL_M, SOLE_TOE_M
from pushrec_cosim.model.posture import POSTURES, QUIET_STANCE_COM_AHEAD_M


def _list_to_tuple(v: object) -> object:
    return tuple(v) if isinstance(v, list) else v


#: Upper bounds: a run simulates seconds, not years (a typo's 1e308 is refused, not run).
MAX_SIMULATED_S = 600.0
MAX_PHASE_S = 60.0
MAX_FORCE_N = 1e5
_Force = Annotated[float, Field(ge=-MAX_FORCE_N, le=MAX_FORCE_N)]
Vec3 = Annotated[tuple[_Force, _Force, _Force], BeforeValidator(_list_to_tuple)]
PositiveS = Annotated[float, Field(gt=0.0, le=MAX_PHASE_S)]


DESIGN_TYPES = ("list", "full_factorial", "latin_hypercube", "one_at_a_time")


_Spec = StrictSpec


class StudyHeader(_Spec):
    """The ``[study]`` table: name, description and run function."""

    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]*$", max_length=100)
    description: str = ""
    run_fn: str | None = Field(default=None, pattern=r"^[A-Za-z_][\w.]*:[A-Za-z_]\w*$",
                               description="'module:function' producing a RunOutcome")


class PushFile(_Spec):
    """The push as written in the file (force vector, or magnitude + direction)."""

    force: Vec3 | None = Field(default=None, description="N, world frame")
    magnitude: float | None = Field(default=None, ge=0.0, le=MAX_FORCE_N, description="N")
    direction_deg: float | None = Field(default=None, ge=-3600.0, le=3600.0,
                                        description="deg, from +y, CCW")
    link: str = Field(default=D.PUSH_LINK, pattern=r"^[A-Za-z_]\w*$")
    onset: float = Field(default=D.PUSH_ONSET_S, ge=0.0, le=MAX_SIMULATED_S,
                         description="s, t_I")
    duration: PositiveS = Field(default=D.PUSH_DURATION_S, description="s, t_B - t_I")

    @model_validator(mode="after")
    def _one_form(self) -> PushFile:
        if self.force is not None and (self.magnitude is not None
                                       or self.direction_deg is not None):
            raise ValueError("give either force or magnitude + direction_deg, not both")
        if self.force is None:
            if self.magnitude is None:
                raise ValueError("give force = [fx, fy, fz] (N) or magnitude (N) + "
                                 "direction_deg (deg)")
            if self.direction_deg is None:
                raise ValueError("magnitude needs direction_deg (deg from +y, counter-"
                                 "clockwise: 0 forward, 90 left, 180 backward)")
        return self

    def force_world(self) -> tuple[float, float, float]:
        """The push force, N, world frame (from ``force`` or magnitude and direction)."""
        if self.force is not None:
            return tuple(float(x) for x in self.force)  # type: ignore[return-value]
        a = math.radians(self.direction_deg)  # type: ignore[arg-type]
        m = float(self.magnitude)  # type: ignore[arg-type]
        return (_clean(-m * math.sin(a)), _clean(m * math.cos(a)), 0.0)


def _clean(x: float) -> float:
    """Round away the float noise of sin/cos (cos 90 deg = 6e-17) so hashes are stable."""
    return round(x, 9) + 0.0


class ScenarioFile(_Spec):
    """The ``[scenario]`` table: environment, initial posture, duration and push."""

    environment: str = Field(default=D.ENVIRONMENT, min_length=1)
    initial_posture: Literal[POSTURES] = D.INITIAL_POSTURE  # type: ignore[valid-type]
    initial_com_ahead_m: float = Field(default=QUIET_STANCE_COM_AHEAD_M, ge=-SOLE_HEEL_M,
                                       le=SOLE_TOE_M, description="m, standing posture")
    duration: float = Field(default=D.SIMULATED_DURATION_S, gt=0.0, le=MAX_SIMULATED_S,
                            description="s simulated")
    push: PushFile


class MethodFile(_Spec):
    """The ``[method]`` table: Table II times and weights, gains, controller settings."""

    reflex_time: PositiveS = D.REFLEX_TIME_S
    step_time: PositiveS = D.STEP_TIME_S
    post_step_time: PositiveS = D.POST_STEP_TIME_S
    h_pst: int = Field(default=D.H_PST, ge=1, le=1000)
    w_v: float = Field(default=D.W_V, ge=0.0)
    w_omega: float = Field(default=D.W_OMEGA, ge=0.0)
    w_t: float = Field(default=D.W_T, ge=0.0)
    gains: Gains = Gains()
    controller: ControllerSettings = ControllerSettings()
    controller_period: float = Field(default=D.CONTROLLER_PERIOD_S, gt=0.0, le=1.0)
    reaction: Literal["contact_change", "contact_addition"] = D.REACTION
    limb: Literal[(*LIMBS, AUTO_LIMB)] = D.LIMB  # type: ignore[valid-type]
    horizon_rounding: Literal["nearest", "floor", "ceil", "exact"] = D.HORIZON_ROUNDING
    max_steps: int = Field(default=D.MAX_STEPS, ge=1, le=20)
    replan_period: float = Field(default=D.REPLAN_PERIOD_S, ge=0.0, le=10.0)
    max_failed_plans: int = Field(default=D.MAX_FAILED_PLANS, ge=0, le=20)


PlantFile = PlantSettings


class FactorRange(_Spec):
    """A factor's range ``low < high`` (``levels`` evenly spaced values in a grid design)."""

    low: float
    high: float
    levels: int | None = Field(default=None, ge=2, le=10_000)

    @model_validator(mode="after")
    def _ordered(self) -> FactorRange:
        if not self.low < self.high:
            raise ValueError(f"low must be < high, got low={self.low}, high={self.high}")
        return self


def _factor_kind(v: object) -> str:
    return "range" if isinstance(v, dict | FactorRange) else "list"


#: A factor: a non-empty list of values, or a range table (discriminated by the input type
#: so that errors speak of the form the user wrote).
FactorValues = Annotated[
    Annotated[Annotated[list[float] | list[str], Field(min_length=1)], Tag("list")]
    | Annotated[FactorRange, Tag("range")],
    Discriminator(_factor_kind)]


class DesignFile(_Spec):
    """The ``[design]`` table: design type, factors, sample count and seed."""

    type: Literal[DESIGN_TYPES]  # type: ignore[valid-type]
    factors: dict[str, FactorValues] = Field(min_length=1)
    n: int | None = Field(default=None, ge=1, le=100_000)
    seed: int | None = Field(default=None, ge=0)


class ReferenceValue(_Spec):
    """A published value and its absolute tolerance (``[reference]``)."""

    value: bool | float | list[float]
    tol: float | None = Field(default=None, ge=0.0, description="absolute, in the field's unit")
    check: bool = Field(default=True, description="false: shown beside ours, not checked")

    @model_validator(mode="after")
    def _checked_has_tol(self) -> ReferenceValue:
        if self.check and self.tol is None:
            raise ValueError("a checked reference value needs a tolerance: add tol = ... "
                             "(or check = false to only show it)")
        return self


class RunFile(_Spec):
    """The run-defining part of a study (what a design point changes)."""

    scenario: ScenarioFile
    method: MethodFile = MethodFile()
    plant: PlantFile = PlantFile()


class StudyFile(RunFile):
    """A whole study file: the run tables plus study header, design and reference."""

    study: StudyHeader
    design: DesignFile | None = None
    reference: dict[str, ReferenceValue] = {}



def numeric_keys() -> dict[str, type]:
    """Dotted keys a design factor may vary, with their type (float or int)."""
    out: dict[str, type] = {}
    _collect(RunFile, "", out)
    return out


def non_numeric_keys() -> set[str]:
    """Dotted keys of a run that a design factor may not vary (not numbers)."""
    out: set[str] = set()
    _collect(RunFile, "", {}, out)
    return out


def _collect(model: type[BaseModel], prefix: str, out: dict[str, type],
             other: set[str] | None = None) -> None:
    for name, field in model.model_fields.items():
        key = f"{prefix}{name}"
        ann: Any = field.annotation  # a class or a typing form (Literal, a union...)
        args = [a for a in getattr(ann, "__args__", ()) if a is not type(None)]
        base = args[0] if len(args) == 1 else ann
        if isinstance(base, type) and issubclass(base, BaseModel):
            _collect(base, key + ".", out, other)
        elif base in (float, int):
            out[key] = base
        elif other is not None:
            other.add(key)
