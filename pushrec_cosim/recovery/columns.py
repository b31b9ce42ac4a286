"""Names and units of a run's time-series columns (result format 5).

A column is named ``<label> [<unit>]``, the label being ``<quantity>.<what>``:

======================================  =======  ==========================================
column                                  unit     what
======================================  =======  ==========================================
``t [s]``                               s        time on the controller clock
``q.base.x|y|z [m]``                    m        pelvis-frame origin, world
``q.base.qx|qy|qz|qw [-]``              ``-``    pelvis orientation, quaternion, world
``q.<joint> [rad]``                     rad      joint angle (39, Pinocchio order)
``v.base.vx|vy|vz [m/s]``               m/s      pelvis linear velocity, *pelvis frame*
``v.base.wx|wy|wz [rad/s]``             rad/s    pelvis angular velocity, *pelvis frame*
``v.<joint> [rad/s]``                   rad/s    joint rate
``tau.<joint> [N.m]``                   N.m      joint torque held over the next period
``com.x|y|z [m]``                       m        centre of mass, world
``com_vel.x|y|z [m/s]``                 m/s      COM velocity, world
``e_kcom [J]``, ``e_kint [J]``          J        the controller's kinetic energies
``force.<limb>.x|y|z [N]``              N        contact force on the sole (palm), world
``moment.<limb>.x|y|z [N.m]``           N.m      contact moment about the sole (palm) origin
``contact.<limb> [-]``                  ``-``    1 when the sole (hand, forearm) touches
``qp_flags [-]``                        ``-``    what the QP gave up (``roles.QP_FLAGS`` bits)
======================================  =======  ==========================================

The ``q.*`` and ``v.*`` blocks are Pinocchio's ``q`` (nq = 46) and ``v`` (nv = 45) in
order, so ``frame[q_names(vh.joint_names)]`` is a configuration. The limbs are the feet
and, from format 5 on, the hands. In a stored Parquet file
each field also carries its unit in its metadata (``unit``) and the schema has the map
``pushrec.units`` (column -> unit). :func:`upgrade_legacy` renames a format-3 frame
(``q_0``, ``com_x``, ``left_foot_fz`` ...) to these names.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import pandas as pd

#: Unit of each quantity (the base coordinates have their own: :data:`BASE_Q`, :data:`BASE_V`).
UNITS = {"t": "s", "q": "rad", "v": "rad/s", "tau": "N.m", "com": "m", "com_vel": "m/s",
         "e_kcom": "J", "e_kint": "J", "force": "N", "moment": "N.m", "contact": "-",
         "qp_flags": "-"}
#: Free-flyer part of ``q``: (coordinate, unit).
BASE_Q = (("x", "m"), ("y", "m"), ("z", "m"), ("qx", "-"), ("qy", "-"), ("qz", "-"),
          ("qw", "-"))
#: Free-flyer part of ``v`` (pelvis frame): (coordinate, unit).
BASE_V = (("vx", "m/s"), ("vy", "m/s"), ("vz", "m/s"), ("wx", "rad/s"), ("wy", "rad/s"),
          ("wz", "rad/s"))
AXES = ("x", "y", "z")

_NAME = re.compile(r"^(?P<label>.+) \[(?P<unit>[^\]]*)\]$")


def name(label: str, unit: str | None = None) -> str:
    """``"<label> [<unit>]"``; ``unit`` defaults to the quantity's (:data:`UNITS`)."""
    if unit is None:
        unit = UNITS[label.split(".", 1)[0]]
    return f"{label} [{unit}]"


def split(column: str) -> tuple[str, str | None]:
    """``(label, unit)`` of a column name (unit None for a name without ``[...]``)."""
    m = _NAME.match(column)
    return (m["label"], m["unit"]) if m else (column, None)


def units_of(columns: Sequence[str]) -> dict[str, str]:
    """Column -> unit for the columns whose name carries one."""
    return {c: u for c in columns if (u := split(c)[1]) is not None}


def q_names(joint_names: Sequence[str]) -> list[str]:
    """The 7 + n configuration columns (free flyer, then joints)."""
    return ([name(f"q.base.{c}", u) for c, u in BASE_Q]
            + [name(f"q.{j}") for j in joint_names])


def v_names(joint_names: Sequence[str]) -> list[str]:
    """The 6 + n velocity columns (free-flyer twist in the pelvis frame, then joints)."""
    return ([name(f"v.base.{c}", u) for c, u in BASE_V]
            + [name(f"v.{j}") for j in joint_names])


def joint_names_of(columns: Sequence[str], quantity: str) -> list[str]:
    """The joints of ``quantity`` (``q``, ``v``, ``tau``) in column order, base left out."""
    out = []
    for c in columns:
        label, _ = split(c)
        q, _, rest = label.partition(".")
        if q == quantity and rest and not rest.startswith("base."):
            out.append(rest)
    return out


def tau_names(joint_names: Sequence[str]) -> list[str]:
    """The joint torque columns."""
    return [name(f"tau.{j}") for j in joint_names]


def vec(quantity: str, *parts: str) -> list[str]:
    """The x, y, z columns of ``quantity`` (``com``, ``com_vel``, ``force`` ...) of ``parts``."""
    stem = ".".join((quantity, *parts))
    return [name(f"{stem}.{a}", UNITS[quantity]) for a in AXES]


def wrench(limb: str) -> list[str]:
    """The six sole wrench columns of ``limb``: force x, y, z then moment x, y, z."""
    return [*vec("force", limb), *vec("moment", limb)]


def contact(limb: str) -> str:
    """The contact flag column of ``limb``."""
    return name(f"contact.{limb}")


def limbs_of(columns: Sequence[str]) -> list[str]:
    """The limbs that have a contact column, in column order."""
    return [split(c)[0].removeprefix("contact.") for c in columns
            if split(c)[0].startswith("contact.")]


T = name("t")
COM = vec("com")
COM_VEL = vec("com_vel")
E_KCOM, E_KINT, QP_FLAGS = name("e_kcom"), name("e_kint"), name("qp_flags")


def run_columns(joint_names: Sequence[str], limbs: Sequence[str], ntau: int) -> list[str]:
    """All the columns of a closed-loop run's log, in order."""
    cols = [T, *q_names(joint_names), *v_names(joint_names), *COM, *COM_VEL, E_KCOM, E_KINT]
    for limb in limbs:
        cols += [*wrench(limb), contact(limb)]
    return [*cols, *tau_names(list(joint_names)[:ntau]), QP_FLAGS]


def upgrade_legacy(frame: pd.DataFrame, joint_names: Sequence[str]) -> pd.DataFrame:
    """A format-3 frame (``q_0``, ``com_x``, ``left_foot_fz`` ...) under today's names.

    A frame without the legacy ``q_0`` column is returned as it is.
    """
    if "q_0" not in frame.columns:
        return frame
    ren: dict[str, str] = {"t": T, "e_kcom": E_KCOM, "e_kint": E_KINT, "qp_flags": QP_FLAGS}
    n = len(joint_names)
    for old, new in (([f"q_{i}" for i in range(7 + n)], q_names(joint_names)),
                     ([f"v_{i}" for i in range(6 + n)], v_names(joint_names)),
                     ([f"tau_{i}" for i in range(n)], tau_names(joint_names))):
        ren.update(zip(old, new, strict=True))
    ren.update(zip([f"com_{a}" for a in AXES], COM, strict=True))
    ren.update(zip([f"com_v{a}" for a in AXES], COM_VEL, strict=True))
    for c in frame.columns:
        if c.endswith("_contact"):
            limb = c.removesuffix("_contact")
            ren[c] = contact(limb)
            ren.update(zip([f"{limb}_{k}" for k in ("fx", "fy", "fz", "tx", "ty", "tz")],
                           wrench(limb), strict=True))
    return frame.rename(columns=ren)
