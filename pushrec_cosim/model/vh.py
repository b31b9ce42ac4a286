"""The virtual human (VH) of the paper: a 45-dof, 79 kg, 1.46 m anthropometric humanoid.

45 dof = a free-flying root (``pelvis``, 6 dof) + 39 revolute joints: 3-dof hips,
knees, 2-dof ankles, two 3-dof spine joints (lumbar, thoracic), a 3-dof neck and per
arm a 2-dof sternoclavicular joint, a 3-dof shoulder, the elbow, forearm pronation and a
2-dof wrist. Segment parameters: :mod:`pushrec_cosim.model.anthropometry` (de Leva 1996,
with a documented trunk-mass compromise that keeps the 0.86 m COM height); joint axes,
ranges and torques: :mod:`pushrec_cosim.model.joint_limits`; tree and URDF text:
:mod:`pushrec_cosim.model.urdf_builder` and ``urdf_writer``.

World frame of the paper: x right, y forward, z up. Standing posture (all joint angles
zero, pelvis at :attr:`VirtualHuman.standing_base_position_m` with identity
orientation): upright, vertical legs, arms hanging, soles on z = 0 with the sole frames
at (-0.1, 0, 0) (left) and (0.1, 0, 0) (right).

The URDF is generated, never committed: :meth:`VirtualHuman.urdf` returns the text,
:func:`urdf_path` writes it once to the temp directory (engines that want a file).
"""

from __future__ import annotations

import functools
import hashlib
import os
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pushrec_cosim.config.paths import cache_dir
from pushrec_cosim.errors import ModelError
from pushrec_cosim.model import anthropometry as anth
from pushrec_cosim.model import body_geometry as geo
from pushrec_cosim.model.joint_limits import JOINT_LIMITS_SOURCES, JointLimit
from pushrec_cosim.model.urdf_builder import AUX_MASS_KG, VHTree, build_tree
from pushrec_cosim.model.urdf_writer import urdf_text

#: Reach allowance beyond the fully extended leg (hip joint centre to ankle joint centre), m.
#: The simple model holds the hip at its standing offset from the COM, but in a real step
#: the swing side of the pelvis drops and rotates forward (pelvic obliquity and rotation of
#: about 5-10 deg; Perry & Burnfield, "Gait Analysis", 2nd ed., 2010, ch. 7) and the COM
#: lowers as the legs spread; together they lengthen the swing foot's reach by several cm.
#: 0.08 m is a modelling choice (not a measured value); docs/planner.md gives the
#: planner's sensitivity to it.
REACH_PELVIS_ALLOWANCE_M = 0.08


@dataclass(frozen=True)
class LimbGeometry:
    """A limb that can make a new contact (used by the planner's reachability test).

    Attributes:
        name: limb name (``"left_foot"``).
        sole_frame: the contact frame at the end of the limb (``"left_sole"``).
        hip_joint: the first joint of the hip chain; the hip joint centre is its origin.
        hip_offset_from_com_m: hip joint centre minus whole-body COM, world axes, m,
            in the standing posture (3,).
        reach_m: maximal distance from the hip joint centre to the ankle joint centre, m
            (the extended leg's hip-to-ankle length + ``REACH_PELVIS_ALLOWANCE_M``).
    """

    name: str
    sole_frame: str
    hip_joint: str
    hip_offset_from_com_m: np.ndarray
    reach_m: float


@dataclass(frozen=True, eq=False)
class VirtualHuman:
    """The generated VH. Build it with :func:`build_vh` (cached, deterministic).

    Arrays are in ``joint_names`` order (the 39 revolute joints in Pinocchio's order,
    which is also the URDF's depth-first order). Units: kg, m, rad, N m.
    """

    urdf_text: str = field(repr=False)
    joint_names: tuple[str, ...]
    link_names: tuple[str, ...]
    mass_kg: float
    stature_m: float
    com_position_world_m: np.ndarray
    com_height_m: float
    hip_height_m: float
    leg_length_m: float
    lower_rad: np.ndarray
    upper_rad: np.ndarray
    effort_Nm: np.ndarray
    damping_Nms_rad: np.ndarray
    link_masses_kg: dict[str, float]
    sole_frames: dict[str, str]
    sole_positions_world_m: dict[str, np.ndarray]
    limbs: dict[str, LimbGeometry]
    standing_base_position_m: np.ndarray
    standing_base_quaternion_xyzw: np.ndarray
    trunk_mass_factor: float
    base_link: str = "pelvis"
    sole_length_m: float = geo.SOLE_HEEL_M + geo.SOLE_TOE_M
    sole_width_m: float = 2.0 * geo.SOLE_HALF_WIDTH_M

    @property
    def n_joints(self) -> int:
        """Number of revolute joints."""
        return len(self.joint_names)

    @property
    def dof(self) -> int:
        """Velocity dimension: 6 (free flyer) + revolute joints."""
        return 6 + self.n_joints

    def urdf(self) -> str:
        """The URDF text (byte-identical across calls and processes)."""
        return self.urdf_text

    def joint_index(self, name: str) -> int:
        """Index of a joint in :attr:`joint_names` (ModelError if unknown)."""
        try:
            return self.joint_names.index(name)
        except ValueError:
            raise ModelError(f"unknown joint {name!r}; the VH joints are "
                             f"{', '.join(self.joint_names)}") from None


def _from_tree(tree: VHTree) -> VirtualHuman:
    text = urdf_text(tree)
    revolute = [j for j in tree.joints if j.kind == "revolute"]
    names = tuple(j.name for j in revolute)
    limits: list[JointLimit] = []
    for j in revolute:
        if j.limit is None:
            raise ModelError(f"revolute joint {j.name} has no limit")
        limits.append(j.limit)
    masses = {x.name: x.mass_kg for x in tree.links}
    total = float(sum(masses.values()))
    com = np.asarray(sum(x.mass_kg * x.com_world for x in tree.links) / total)
    lm = tree.landmarks
    hip_height = float(lm["hip"][2])
    leg_length = float(np.linalg.norm(lm["hip"] - lm["sole"]))
    soles = {"left_foot": "left_sole", "right_foot": "right_sole"}
    sole_pos = {"left_foot": geo.ANKLE_LEFT_WORLD_M.copy(),
                "right_foot": geo.ANKLE_RIGHT_WORLD_M.copy()}
    for limb, frame in soles.items():
        built = tree.link(frame).origin_world
        if not np.allclose(built, sole_pos[limb], atol=1e-12):
            raise ModelError(f"{frame} built at {built}, expected {sole_pos[limb]}")
    limbs = {}
    for limb, side in (("left_foot", "left"), ("right_foot", "right")):
        hip = tree.link(f"{side}_hip_flexion_link").origin_world
        hip_to_ankle = leg_length - geo.ANKLE_HEIGHT_M  # legs vertical when standing
        limbs[limb] = LimbGeometry(limb, soles[limb], f"{side}_hip_flexion", hip - com,
                                   hip_to_ankle + REACH_PELVIS_ALLOWANCE_M)
    return VirtualHuman(
        urdf_text=text, joint_names=names, link_names=tuple(x.name for x in tree.links),
        mass_kg=total, stature_m=float(lm["vertex"][2]), com_position_world_m=com,
        com_height_m=float(com[2]), hip_height_m=hip_height, leg_length_m=leg_length,
        lower_rad=np.array([lim.lower_rad for lim in limits]),
        upper_rad=np.array([lim.upper_rad for lim in limits]),
        effort_Nm=np.array([lim.effort_Nm for lim in limits]),
        damping_Nms_rad=np.array([lim.damping_Nms_rad for lim in limits]),
        link_masses_kg=masses, sole_frames=soles, sole_positions_world_m=sole_pos,
        limbs=limbs, standing_base_position_m=tree.link("pelvis").origin_world.copy(),
        standing_base_quaternion_xyzw=np.array([0.0, 0.0, 0.0, 1.0]),
        trunk_mass_factor=tree.trunk_mass_factor)


@functools.cache
def build_vh() -> VirtualHuman:
    """The VH (built once per process; treat its arrays as read-only)."""
    vh = _from_tree(build_tree())
    for a in (vh.lower_rad, vh.upper_rad, vh.effort_Nm, vh.com_position_world_m,
              vh.standing_base_position_m, vh.standing_base_quaternion_xyzw):
        a.setflags(write=False)
    return vh


def urdf_path(vh: VirtualHuman | None = None) -> Path:
    """Write the URDF once to ``<tmp>/pushrec_cosim/vh-<sha256[:16]>.urdf``; its path.

    The name holds a hash of the content, so a changed model never reuses a stale
    file; the write is atomic (temp file + rename), so parallel workers are safe.
    """
    text = (vh or build_vh()).urdf()
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    folder = cache_dir()
    path = folder / f"vh-{digest}.urdf"
    if path.is_file() and path.read_text() == text:
        return path
    folder.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".vh-", suffix=".urdf")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, path)
    return path


def joint_index_map(other_names: Sequence[str], vh: VirtualHuman | None = None) -> np.ndarray:
    """Indices of the VH joints in another engine's joint list (e.g. PyBullet's).

    Returns ``idx`` (39,) with ``other_names[idx[i]] == vh.joint_names[i]``, so
    ``x_vh = x_other[idx]`` gathers into VH order and ``x_other[idx] = x_vh`` scatters
    back. Extra names in ``other_names`` (fixed joints) are ignored.

    Raises:
        ModelError: a VH joint is missing from ``other_names``.
    """
    vh = vh or build_vh()
    where = {n: i for i, n in enumerate(other_names)}
    missing = [n for n in vh.joint_names if n not in where]
    if missing:
        raise ModelError(f"joints missing from the other engine's list: {', '.join(missing)}; "
                         "load the URDF of pushrec_cosim.model.vh.urdf_path()")
    return np.array([where[n] for n in vh.joint_names], dtype=int)


def model_info(vh: VirtualHuman | None = None) -> dict:
    """Summary for ``pushrec model info``: dof, mass, stature, COM, joints, soles."""
    vh = vh or build_vh()
    n_aux = sum(1 for m in vh.link_masses_kg.values() if m == AUX_MASS_KG)
    return {
        "dof": vh.dof,
        "mass": vh.mass_kg,
        "stature": vh.stature_m,
        "com_height": vh.com_height_m,
        "com_position": vh.com_position_world_m.tolist(),
        "hip_height": vh.hip_height_m,
        "leg_length": vh.leg_length_m,
        "base_link": vh.base_link,
        "standing_base_position": vh.standing_base_position_m.tolist(),
        "joints": [{"name": n, "lower": float(lo), "upper": float(up), "effort": float(e)}
                   for n, lo, up, e in zip(vh.joint_names, vh.lower_rad, vh.upper_rad,
                                           vh.effort_Nm, strict=True)],
        "soles": [{"name": frame, "limb": limb, "length": vh.sole_length_m,
                   "width": vh.sole_width_m,
                   "position": vh.sole_positions_world_m[limb].tolist(),
                   "reach": vh.limbs[limb].reach_m}
                  for limb, frame in vh.sole_frames.items()],
        "source": [anth.DE_LEVA_CITATION, *JOINT_LIMITS_SOURCES,
                   "Mansour, Micaelli, Lemerle: Humanoid push recovery control in case of "
                   "multiple non-coplanar contacts (Section IV: 45 dof, 1.46 m, 79 kg)"],
        "notes": [
            f"lengths scaled from de Leva's 1.741 m subject by {anth.LENGTH_SCALE:.4f}",
            f"trunk mass fractions x {vh.trunk_mass_factor:.3f} (then renormalised to "
            f"{anth.VH_MASS_KG:g} kg) so the standing COM is {anth.VH_COM_HEIGHT_M} m above "
            "the soles; de Leva's own fractions give 0.834 m",
            f"{n_aux} auxiliary links (intermediate links of multi-dof joints, clavicles, "
            f"soles) of {AUX_MASS_KG:g} kg each, taken off their segment",
            f"reach = hip-to-ankle length + {REACH_PELVIS_ALLOWANCE_M} m pelvis allowance "
            "(hip joint centre to ankle joint centre)",
            "zero joint angles = standing posture, forearms neutral (palms facing thighs)",
            "load in PyBullet with URDF_USE_INERTIA_FROM_FILE, else it recomputes inertias "
            "from the collision shapes",
        ],
    }
