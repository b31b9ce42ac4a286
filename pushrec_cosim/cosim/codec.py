"""The one codec of the FMU interface (:mod:`.interface`): Python objects <-> FMI values.

Encoders return ``{variable name: value}`` with vectors whole (``{"q": array(46)}``), the
form the pythonfmu adapters store (:func:`pushrec_cosim.cosim.adapter.store`); a master
writes them as scalars with :func:`scalars` (``q[1]`` ... ``q[46]``). Decoders read either
form: a mapping of whole vectors (the adapters' values), of FMI scalar names (a dict, or an
object with ``vec(name, n)`` such as the master's signals). String variables are optional
when decoding (a master reads them only when needed).

* observations: the Plant's outputs, :class:`~pushrec_cosim.plant.base.PlantObservation`;
* the support-change command (Planner outputs = Controller inputs);
* the Planner's outputs, :class:`~pushrec_cosim.recovery.roles.PlannerOutput`;
* the Controller's outputs, :class:`~pushrec_cosim.recovery.roles.ControllerOutput`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from pushrec_cosim.cosim.interface import (
    NQ,
    NTAU,
    NV,
    SOLES,
    fall_code,
    infeasible_code,
    limb_index,
    limb_name,
)
from pushrec_cosim.plant.base import PlantObservation

if TYPE_CHECKING:  # imported where decoded: the Plant FMU imports neither
    from pushrec_cosim.recovery.roles import ControllerOutput, PlannerOutput
    from pushrec_cosim.wbc import SupportChangeCommand

COMMAND_VECTORS = {"command_P": 3, "command_normal": 3}


def _vec(m: Any, name: str, n: int) -> np.ndarray:
    """Vector ``name`` of length n as a new float array, from either mapping form."""
    vec = getattr(m, "vec", None)
    if vec is not None:
        return vec(name, n)
    if name in m:
        return np.array(m[name], dtype=float)
    return np.array([m[f"{name}[{i}]"] for i in range(1, n + 1)], dtype=float)


def _xyz(v: np.ndarray) -> tuple[float, float, float]:
    """A 3-vector as a tuple of Python floats."""
    x, y, z = (float(c) for c in v)
    return x, y, z


def _optional(m: Any, name: str) -> Any:
    """``m[name]``, or None when ``m`` lacks it (an optional String variable)."""
    try:
        return m[name]
    except KeyError:
        return None


def scalars(values: Mapping[str, Any]) -> dict[str, Any]:
    """``{"q": [a, b]}`` -> ``{"q[1]": a, "q[2]": b}``; scalars unchanged."""
    out: dict[str, Any] = {}
    for name, value in values.items():
        if isinstance(value, np.ndarray | tuple | list):
            out.update((f"{name}[{i}]", x) for i, x in enumerate(value, start=1))
        else:
            out[name] = value
    return out


# ------------------------------------------------------------------- observations
def encode_observation(obs: PlantObservation) -> dict[str, Any]:
    """The Plant's outputs of ``obs`` (``fall_reason`` empty when it has none)."""
    out: dict[str, Any] = {"q": obs.q, "v": obs.v, "com": obs.com_world,
                           "com_vel": obs.com_velocity_world}
    for s in SOLES:
        out[f"{s}_contact"] = bool(obs.sole_in_contact[s])
        out[f"{s}_wrench"] = obs.sole_wrench_world[s]
    out["fallen"], out["fall_reason"] = bool(obs.fallen), obs.fall_reason or ""
    out["fall_code"] = fall_code(obs.fall_reason) if obs.fallen else 0
    return out


def decode_observation(m: Any, time_s: float) -> PlantObservation:
    """The Plant's outputs at ``time_s`` (no COPs or touching links: not FMU outputs)."""
    return PlantObservation(
        time_s=time_s, q=_vec(m, "q", NQ), v=_vec(m, "v", NV), com_world=_vec(m, "com", 3),
        com_velocity_world=_vec(m, "com_vel", 3),
        sole_in_contact={s: bool(m[f"{s}_contact"]) for s in SOLES},
        sole_wrench_world={s: _vec(m, f"{s}_wrench", 6) for s in SOLES},
        sole_cop_world=dict.fromkeys(SOLES), touching_links=(), fallen=bool(m["fallen"]),
        fall_reason=_optional(m, "fall_reason") or None)


# ------------------------------------------------------------------------ command
def encode_command(c: SupportChangeCommand) -> dict[str, Any]:
    """The ``command_*`` values of ``c`` (the limb as its 1-based :data:`LIMBS` index)."""
    return {"command_limb": limb_index(c.limb), "command_P": c.target_position_world,
            "command_normal": c.target_normal_world, "command_lift_off": c.lift_off_s,
            "command_step_time": c.step_time_s, "command_mu": c.mu,
            "command_over_z": c.over_z_m, "command_over_from": c.over_from,
            "command_over_to": c.over_to}


def decode_command(m: Any) -> SupportChangeCommand | None:
    """The command of the ``command_*`` values (None: no command, id or limb 0)."""
    from pushrec_cosim.wbc import SupportChangeCommand

    if int(m["command_id"]) <= 0:
        return None
    limb = limb_name(int(m["command_limb"]))
    if limb is None:
        return None
    return SupportChangeCommand(
        limb=limb, target_position_world=_xyz(_vec(m, "command_P", 3)),
        target_normal_world=_xyz(_vec(m, "command_normal", 3)),
        lift_off_s=float(m["command_lift_off"]), step_time_s=float(m["command_step_time"]),
        mu=float(m["command_mu"]), over_z_m=float(m["command_over_z"]),
        over_from=float(m["command_over_from"]), over_to=float(m["command_over_to"]))


# ---------------------------------------------------------------- planner outputs
def encode_planner_output(o: PlannerOutput) -> dict[str, Any]:
    """The Planner's outputs (the command's values only once there is one)."""
    out: dict[str, Any] = {"command_id": o.command_id}
    if o.command is not None:
        out.update(encode_command(o.command))
    out.update(infeasible=o.infeasible_reason is not None,
               infeasible_reason=o.infeasible_reason or "",
               infeasible_code=infeasible_code(o.infeasible_reason),
               swing_limb=limb_index(o.swing_limb), landed=bool(o.landed),
               has_touchdown=o.touchdown_position is not None)
    if o.touchdown_position is not None:
        out["touchdown_position"] = o.touchdown_position
    out["offline_time"] = float(o.offline_time_s)
    return out


def decode_planner_output(m: Any, into: PlannerOutput) -> PlannerOutput:
    """Update ``into`` (the previous step's decoding) from the Planner's outputs.

    The command is decoded only when its id changes. Without the ``infeasible_reason``
    String an infeasible plan reads ``"planner infeasible"``.
    """
    o = into
    cid = int(m["command_id"])
    if cid != o.command_id:
        o.command_id, o.command = cid, decode_command(m)
    o.swing_limb = limb_name(int(m["swing_limb"]))
    o.landed = bool(m["landed"])
    if m["has_touchdown"]:
        o.touchdown_position = _vec(m, "touchdown_position", 3)
    o.offline_time_s = float(m["offline_time"])
    o.infeasible_reason = ((_optional(m, "infeasible_reason") or "planner infeasible")
                           if m["infeasible"] else None)
    return o


# ------------------------------------------------------------- controller outputs
def encode_controller_output(out: ControllerOutput) -> dict[str, Any]:
    """The Controller's outputs of ``out`` (sole positions are not FMU outputs)."""
    values: dict[str, Any] = {"tau": out.tau}
    for s in SOLES:
        values[f"{s}_established"] = s in out.established
    values["e_kcom"], values["e_kint"] = float(out.e_kcom_J), float(out.e_kint_J)
    values["qp_flags"] = int(out.qp_flags)
    return values


def decode_controller_output(m: Any) -> ControllerOutput:
    """The Controller's outputs (sole positions are not FMU outputs: empty)."""
    from pushrec_cosim.recovery.roles import ControllerOutput

    return ControllerOutput(
        tau=_vec(m, "tau", NTAU),
        established=frozenset(s for s in SOLES if m[f"{s}_established"]),
        e_kcom_J=float(m["e_kcom"]), e_kint_J=float(m["e_kint"]), sole_positions_world={},
        qp_flags=int(m["qp_flags"]))
