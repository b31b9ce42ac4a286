"""The FMI interfaces of the three FMUs: one table of variables per unit (no FMI code here).

The adapters in ``fmus/`` register these variables, the FMU builder writes their units
into the modelDescription, the SSP writer connects them and the master finds their value
references by name. Vectors use FMI structured names, 1-based: ``q[1]`` ... ``q[46]``.

Per-contact variables are named after the limb (``left_foot_contact``,
``left_foot_wrench[1..6]``, ``right_hand_contact``); the limbs are :data:`SOLES`, the feet
and the hands (a hand's "sole" is its palm, its wrench about the palm frame's origin). A
limb in the support-change command is an Integer index into :data:`LIMBS`, 1-based (0:
none).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from pushrec_cosim.config.settings import LIMBS

NQ, NV, NTAU = 46, 45, 39
SOLES = LIMBS

#: Per-element units of q and v (Pinocchio order, see :mod:`pushrec_cosim.plant.base`).
Q_UNITS = ("m",) * 3 + ("1",) * 4 + ("rad",) * (NQ - 7)
V_UNITS = ("m/s",) * 3 + ("rad/s",) * 3 + ("rad/s",) * (NV - 6)
WRENCH_UNITS = ("N",) * 3 + ("N.m",) * 3


@dataclass(frozen=True)
class Var:
    """One FMI variable or a vector of them (``size`` > 0).

    ``unit`` is the FMI unit of a Real (one per element for a vector, or one for all);
    Integer, Boolean and String variables carry their meaning in ``description``.
    ``key`` (parameters only): the dotted key of :class:`ResolvedRun` it overrides; a
    parameter without one is a setting of the FMU itself, starting at ``default``.
    """

    name: str
    type: str  # "Real" | "Integer" | "Boolean" | "String"
    causality: str  # "parameter" | "input" | "output" | "local" (a String for the log)
    description: str
    unit: str | tuple[str, ...] = ""
    size: int = 0
    key: str | None = None
    default: str = ""

    @property
    def names(self) -> list[str]:
        """The FMI scalar names: ``name``, or ``name[1]`` ... ``name[size]`` for a vector."""
        if self.size == 0:
            return [self.name]
        return [f"{self.name}[{i}]" for i in range(1, self.size + 1)]

    def unit_of(self, i: int) -> str:
        """Unit of element ``i`` (0-based)."""
        return self.unit if isinstance(self.unit, str) else self.unit[i]

    @property
    def variability(self) -> str:
        """FMI variability: fixed for parameters, continuous for Reals, else discrete."""
        if self.causality == "parameter":
            return "fixed"
        return "continuous" if self.type == "Real" else "discrete"


def _q(c: str) -> Var:
    return Var("q", "Real", c, "configuration: pelvis position (world, m), quaternion "
               "(x, y, z, w), 39 joint angles (rad), Pinocchio order", Q_UNITS, NQ)


def _v(c: str) -> Var:
    return Var("v", "Real", c, "velocity: pelvis linear (m/s) and angular (rad/s) in the "
               "pelvis frame, 39 joint rates (rad/s)", V_UNITS, NV)


def _contacts(c: str) -> list[Var]:
    return [Var(f"{s}_contact", "Boolean", c, f"{s} ({_what(s)}) touches the environment "
                "(plant)") for s in SOLES]


def _what(limb: str) -> str:
    return "its palm or forearm" if limb.endswith("hand") else "its sole"


def _established(c: str) -> list[Var]:
    return [Var(f"{s}_established", "Boolean", c,
                f"the controller treats the {s} contact as established") for s in SOLES]


RUN_JSON = Var("run_json", "String", "parameter",
               "the run: ResolvedRun JSON (pushrec_cosim.config.run); the individual "
               "parameters override its fields when set")
ENVIRONMENT = Var("environment", "String", "parameter",
                  "environment name (studies/environments); set: replaces the embedded "
                  "environment", key="scenario.environment")
ONSET = Var("push_onset", "Real", "parameter", "push onset t_I", "s",
            key="scenario.push.onset")
PUSH_DURATION = Var("push_duration", "Real", "parameter", "push duration t_B - t_I", "s",
                    key="scenario.push.duration")
PERIOD = Var("controller_period", "Real", "parameter",
             "controller period = communication step", "s", key="method.controller_period")

#: The Plant's ``fall_code``: index -> meaning (the text starts as the plant words it).
FALL_CODES = ("not fallen", "pelvis below the fall height",
              "a body other than the soles touches the environment", "self-collision")
_FALL_PREFIXES = ((1, "pelvis below"), (3, "self_collision"))
#: The Planner's ``infeasible_code``: index -> reason of PlannerInfeasible (0: feasible).
INFEASIBLE_CODES = ("feasible", "no_contacts", "no_static", "no_feasible_P",
                    "step_phase_infeasible", "no_limb", "unbounded", "beyond_box", "bad_state",
                    "bad_config", "bad_h_pst", "bad_limb", "bad_reaction", "infeasible",
                    "across_body")
OTHER_CODE = 99


def fall_code(reason: str | None) -> int:
    """The Plant's ``fall_code`` of a fall reason (None: 0, not fallen)."""
    if not reason:
        return 0
    for code, prefix in _FALL_PREFIXES:
        if reason.startswith(prefix):
            return code
    return 2 if reason.endswith("touches the environment") else OTHER_CODE


def infeasible_code(reason: str | None) -> int:
    """The Planner's ``infeasible_code`` of ``"planner infeasible (<reason>): ..."``."""
    if not reason:
        return 0
    m = re.match(r"planner infeasible \((\w+)\)", reason)
    token = m.group(1) if m else "infeasible"
    return INFEASIBLE_CODES.index(token) if token in INFEASIBLE_CODES else OTHER_CODE


PLANT: tuple[Var, ...] = (
    RUN_JSON, ENVIRONMENT,
    Var("push_link", "String", "parameter", "link the push acts on",
        key="scenario.push.link"),
    Var("push_force", "Real", "parameter", "push force, world frame", "N", 3,
        key="scenario.push.force"),
    ONSET, PUSH_DURATION,
    Var("time_step", "Real", "parameter", "physics step (the communication step must be a "
        "whole multiple)", "s", key="plant.time_step"),
    Var("plant_engine", "String", "parameter", "the simulator behind the FMU: pybullet, or "
        "fake (a scripted kinematic plant for tests; JSON options, see "
        "pushrec_cosim.plant.factory)", default="pybullet"),
    Var("tau", "Real", "input", "joint torques held over the step, Pinocchio joint order",
        "N.m", NTAU),
    _q("output"), _v("output"),
    Var("com", "Real", "output", "whole-body centre of mass, world", "m", 3),
    Var("com_vel", "Real", "output", "whole-body COM velocity, world", "m/s", 3),
    *_contacts("output"),
    *[Var(f"{s}_wrench", "Real", "output", f"environment wrench on the {s} ({_what(s)}), "
          "world axes: force (N), torque about the sole (palm) origin (N.m)", WRENCH_UNITS, 6)
      for s in SOLES],
    Var("fallen", "Boolean", "output", "the VH has fallen (pelvis low or a body other than "
        "the soles touches)"),
    Var("fall_code", "Integer", "output", "why the VH has fallen: " + "; ".join(
        f"{i} {text}" for i, text in enumerate(FALL_CODES)) + f"; {OTHER_CODE} another reason "
        "(text: the log and fall_reason)"),
    Var("fall_reason", "String", "local", "why the VH has fallen, in words (empty: not "
        "fallen); also logged (status Warning)"),
)

OVER_NAMES = ("command_over_z", "command_over_from", "command_over_to")


def _over(causality: str) -> tuple[Var, ...]:
    """The command's obstacle clearance: a height kept over a part of the travel."""
    return (Var("command_over_z", "Real", causality, "the swing sole stays above this "
                "height over [from, to] of its horizontal travel (-1000: no obstacle)", "m"),
            Var("command_over_from", "Real", causality, "start of that part of the travel "
                "(0: lift-off, 1: P)", "1"),
            Var("command_over_to", "Real", causality, "end of that part of the travel", "1"))


CONTROLLER: tuple[Var, ...] = (
    RUN_JSON, PERIOD,
    Var("w_v", "Real", "parameter", "weight of the COM kinetic energy", "1",
        key="method.w_v"),
    Var("w_omega", "Real", "parameter", "weight of the internal kinetic energy", "1",
        key="method.w_omega"),
    Var("w_t", "Real", "parameter", "weight of the swing tracking task", "1",
        key="method.w_t"),
    Var("kp_lin", "Real", "parameter", "swing PD gain, position", "1/s2",
        key="method.gains.kp_lin"),
    Var("kd_lin", "Real", "parameter", "swing PD gain, velocity", "1/s",
        key="method.gains.kd_lin"),
    Var("kp_rot", "Real", "parameter", "swing PD gain, orientation", "1/s2",
        key="method.gains.kp_rot"),
    Var("kd_rot", "Real", "parameter", "swing PD gain, angular velocity", "1/s",
        key="method.gains.kd_rot"),
    _q("input"), _v("input"), *_contacts("input"),
    Var("command_id", "Integer", "input", "support-change command number (0: none; a new "
        "number makes the controller take the command)"),
    Var("command_limb", "Integer", "input", "limb of the command, 1-based index into "
        "(left_foot, right_foot, left_hand, right_hand); 0: none"),
    Var("command_P", "Real", "input", "target contact position P, world", "m", 3),
    Var("command_normal", "Real", "input", "target surface normal, world", "1", 3),
    Var("command_lift_off", "Real", "input", "lift-off time", "s"),
    Var("command_step_time", "Real", "input", "swing duration (touch-down = lift-off + "
        "step time)", "s"),
    Var("command_mu", "Real", "input", "friction coefficient of the target surface", "1"),
    *_over("input"),
    Var("tau", "Real", "output", "joint torques for [t, t + period), Pinocchio order",
        "N.m", NTAU),
    *_established("output"),
    Var("e_kcom", "Real", "output", "COM kinetic energy", "J"),
    Var("e_kint", "Real", "output", "internal kinetic energy", "J"),
    Var("qp_flags", "Integer", "output", "what the step's QP gave up, bits: 1 joint-limit "
        "slack, 2 relaxed (hard QP infeasible), 4 COP margin, 8 minimum normal force, "
        "16 contact acceleration (0: the hard problem held)"),
)

PLANNER: tuple[Var, ...] = (
    RUN_JSON, ENVIRONMENT, ONSET, PUSH_DURATION, PERIOD,
    Var("reflex_time", "Real", "parameter", "reflex time t_BR - t_I", "s",
        key="method.reflex_time"),
    Var("step_time", "Real", "parameter", "step time t_E - t_BR", "s",
        key="method.step_time"),
    Var("post_step_time", "Real", "parameter", "post-step time", "s",
        key="method.post_step_time"),
    Var("h_pst", "Integer", "parameter", "planner horizon steps over the post-step time "
        "(-)", key="method.h_pst"),
    Var("reaction", "String", "parameter", "contact_change or contact_addition",
        key="method.reaction"),
    Var("limb", "String", "parameter", "limb of the first support change",
        key="method.limb"),
    _q("input"),
    Var("com", "Real", "input", "whole-body COM, world", "m", 3),
    Var("com_vel", "Real", "input", "whole-body COM velocity, world", "m/s", 3),
    *_contacts("input"),
    *[Var(f"{s}_fz", "Real", "input", f"vertical force on the {s} sole, world", "N")
      for s in SOLES],
    *_established("input"),
    Var("stopped", "Boolean", "input", "the VH has come to a full stop (master's monitor): "
        "cancels successive support changes"),
    Var("command_id", "Integer", "output", "support-change command number (0: none)"),
    Var("command_limb", "Integer", "output", "limb of the command, 1-based index into "
        "(left_foot, right_foot, left_hand, right_hand); 0: none"),
    Var("command_P", "Real", "output", "target contact position P, world", "m", 3),
    Var("command_normal", "Real", "output", "target surface normal, world", "1", 3),
    Var("command_lift_off", "Real", "output", "lift-off time", "s"),
    Var("command_step_time", "Real", "output", "swing duration", "s"),
    Var("command_mu", "Real", "output", "friction coefficient of the target surface", "1"),
    *_over("output"),
    Var("infeasible", "Boolean", "output", "the planner found no stabilising support change"),
    Var("infeasible_code", "Integer", "output", "why the plan is infeasible: " + "; ".join(
        f"{i} {text}" for i, text in enumerate(INFEASIBLE_CODES)) + f"; {OTHER_CODE} another "
        "reason (text: the log and infeasible_reason)"),
    Var("infeasible_reason", "String", "local", "why the plan is infeasible, in words (empty: "
        "it is not); also logged (status Warning)"),
    Var("swing_limb", "Integer", "output", "limb of the current swing, 1-based into LIMBS; "
        "0: none"),
    Var("landed", "Boolean", "output", "the swing limb has touched down"),
    Var("has_touchdown", "Boolean", "output", "touchdown_position is set"),
    Var("touchdown_position", "Real", "output", "sole position at the first touch-down, "
        "world", "m", 3),
    Var("offline_time", "Real", "output", "wall time spent planning so far", "s"),
    Var("plans_json", "String", "local", "JSON list of the planner's decisions so far (the "
        "run record's planner records)"),
)

UNITS: dict[str, tuple[Var, ...]] = {"Plant": PLANT, "Controller": CONTROLLER,
                                     "Planner": PLANNER}

_XYZ = ("x", "y", "z")
_WRENCH = ("force x", "force y", "force z", "torque x", "torque y", "torque z")


def element_labels(var: Var, joint_names: tuple[str, ...]) -> list[str]:
    """What each element of a vector is (``q[8]`` -> ``"left_hip_flexion angle"``).

    ``joint_names``: the VH's 39 joints in Pinocchio order (:attr:`VirtualHuman.joint_names`).
    """
    if var.name == "q":
        return ([f"pelvis position {a}" for a in _XYZ]
                + [f"pelvis quaternion {a}" for a in (*_XYZ, "w")]
                + [f"{j} angle" for j in joint_names])
    if var.name == "v":
        return ([f"pelvis linear velocity {a} (pelvis frame)" for a in _XYZ]
                + [f"pelvis angular velocity {a} (pelvis frame)" for a in _XYZ]
                + [f"{j} rate" for j in joint_names])
    if var.name == "tau":
        return [f"{j} torque" for j in joint_names]
    if var.name.endswith("_wrench"):
        return list(_WRENCH)
    if var.size == 3:
        return list(_XYZ)
    return [f"element {i}" for i in range(1, var.size + 1)]


def limb_index(limb: str | None) -> int:
    """The 1-based index of ``limb`` in :data:`LIMBS`; 0 for None."""
    return 0 if limb is None else LIMBS.index(limb) + 1


def limb_name(index: int) -> str | None:
    """The limb of a 1-based :data:`LIMBS` index; None for 0 (or below)."""
    return None if index <= 0 else LIMBS[index - 1]


def _vec(var: str, n: int) -> list[str]:
    return [f"{var}[{i}]" for i in range(1, n + 1)]


def connections() -> list[tuple[str, str, str, str]]:
    """(from unit, output, to unit, input), one per scalar: the system of Fig. 5.

    The Planner's ``stopped`` input is not connected: the master's run monitor sets it
    (left unconnected, it stays false and successive support changes are not cancelled).
    """
    out: list[tuple[str, str, str, str]] = []

    def link(src: str, names: list[str], dst: str, dst_names: list[str] | None = None):
        out.extend((src, a, dst, b) for a, b in zip(names, dst_names or names, strict=True))

    link("Plant", _vec("q", NQ), "Controller")
    link("Plant", _vec("v", NV), "Controller")
    link("Plant", _vec("q", NQ), "Planner")
    link("Plant", _vec("com", 3) + _vec("com_vel", 3), "Planner")
    for s in SOLES:
        link("Plant", [f"{s}_contact"], "Controller")
        link("Plant", [f"{s}_contact"], "Planner")
        link("Plant", [f"{s}_wrench[3]"], "Planner", [f"{s}_fz"])
        link("Controller", [f"{s}_established"], "Planner")
    link("Controller", _vec("tau", NTAU), "Plant")
    command = (["command_id", "command_limb", *_vec("command_P", 3), *_vec("command_normal", 3),
                "command_lift_off", "command_step_time", "command_mu", *OVER_NAMES])
    link("Planner", command, "Controller")
    return out


def var_type(unit: str, name: str) -> str:
    """The FMI type of the scalar ``name`` (``q[3]`` or ``fallen``) of ``unit``."""
    base = name.split("[", 1)[0]
    for v in UNITS[unit]:
        if v.name == base:
            return v.type
    raise KeyError(f"{unit} has no variable {name!r}")
