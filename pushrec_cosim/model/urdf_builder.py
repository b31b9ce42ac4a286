"""Kinematic tree of the virtual human (links, joints, masses); text: ``urdf_writer``.

Frames: every link frame is parallel to the world frame in the standing posture (all
joint angles zero), so joint origins are pure translations (rpy = 0) and segment
inertias are diagonal in their link frames. A link frame sits at the centre of the
joint that moves it; the root ``pelvis`` frame sits at the pelvis COM, so PyBullet's
base frame (the base *inertial* frame) and the URDF/Pinocchio root frame coincide.

Vertical stack, m above the soles: ankle ``ANKLE_HEIGHT_M``, then the de Leva shank,
thigh, lower, middle and upper trunk lengths (LMAL-KJC-HJC-OMPH-XYPH-SUPR); the head
(VERT-CERV) hangs from the vertex at the stature, so the neck joint is at the cervicale
height. Hip joint centres at x = +-0.1 m (the paper's ankle positions: vertical legs).
Shoulder joint centres at x = +-``SHOULDER_HALF_WIDTH_M``, ``SHOULDER_DROP_M`` below the
suprasternale; sternoclavicular joints at x = +-``STERNOCLAVICULAR_HALF_WIDTH_M``.

Mass bookkeeping (PyBullet gives a link without ``<inertial>`` 1 kg; Pinocchio merges
fixed-joint children into their parent): every link has an explicit inertial. The
intermediate links of multi-dof joints, the clavicles and the soles are *auxiliary*
links of ``AUX_MASS_KG`` each, taken off the segment they belong to, so the total is
exactly the VH mass in both engines.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pushrec_cosim.model import anthropometry as anth
from pushrec_cosim.model import body_geometry as geo
from pushrec_cosim.model.joint_limits import (
    ARM,
    LEG,
    NECK,
    SPINE,
    JointLimit,
    sided,
)

#: Mass and principal moment of an auxiliary link, kg and kg m^2.
AUX_MASS_KG = 1e-3
AUX_INERTIA_KGM2 = 1e-7
#: Hip joint centre half distance, m (= |ankle x|: vertical legs).
HIP_HALF_WIDTH_M = float(abs(geo.ANKLE_LEFT_WORLD_M[0]))
#: Shoulder geometry, m (design choices: broad shoulders so the hanging arms clear the
#: thighs of this heavy body).
SHOULDER_HALF_WIDTH_M = 0.18
SHOULDER_DROP_M = 0.03
STERNOCLAVICULAR_HALF_WIDTH_M = 0.02
#: Head collision sphere radius, m (its top is the vertex, at the stature).
HEAD_RADIUS_M = 0.095


@dataclass(frozen=True)
class Shape:
    """A collision (and visual) shape in its link frame.

    ``box`` size = full edges, ``cylinder`` size = (radius, length) along z, ``sphere``
    size = (radius,); m.
    """

    kind: str
    size: tuple[float, ...]
    xyz: tuple[float, float, float]


@dataclass(frozen=True)
class LinkSpec:
    """One URDF link. Positions in m, world axes (= link axes at the standing posture)."""

    name: str
    origin_world: np.ndarray
    mass_kg: float
    com_local: np.ndarray
    inertia_diag_kgm2: np.ndarray
    shapes: tuple[Shape, ...] = ()

    @property
    def com_world(self) -> np.ndarray:
        """Centre of mass of the link, m, world (standing posture)."""
        return self.origin_world + self.com_local


@dataclass(frozen=True)
class JointSpec:
    """One URDF joint (``revolute`` or ``fixed``); ``limit`` is None for fixed joints."""

    name: str
    kind: str
    parent: str
    child: str
    limit: JointLimit | None


@dataclass(frozen=True)
class VHTree:
    """Links and joints in depth-first order (siblings sorted by joint name)."""

    links: tuple[LinkSpec, ...]
    joints: tuple[JointSpec, ...]
    trunk_mass_factor: float
    landmarks: dict[str, np.ndarray]

    def link(self, name: str) -> LinkSpec:
        """The link named ``name``."""
        return next(x for x in self.links if x.name == name)


@dataclass(frozen=True)
class _Body:
    name: str
    segment: str | None      # de Leva segment, None for an auxiliary body
    parent: str | None
    chain: tuple[JointLimit, ...]
    centre_world: np.ndarray  # joint centre = link origin, m
    com_world: np.ndarray
    shapes: tuple[Shape, ...] = ()
    long_axis: str = "z"
    swap: bool = False


def _v(x: float, y: float, z: float) -> np.ndarray:
    return np.array([x, y, z], dtype=float)


def landmarks() -> dict[str, np.ndarray]:
    """Joint centres and trunk landmarks on the left side and midline, world, m."""
    length = anth.segment_length_m
    z_ankle = geo.ANKLE_HEIGHT_M
    z_knee = z_ankle + length("shank")
    z_hip = z_knee + length("thigh")
    z_omph = z_hip + length("lower_trunk")
    z_xyph = z_omph + length("mid_trunk")
    z_supr = z_xyph + length("upper_trunk")
    z_sjc = z_supr - SHOULDER_DROP_M
    z_elbow = z_sjc - length("upper_arm")
    z_wrist = z_elbow - length("forearm")
    hx, sx = HIP_HALF_WIDTH_M, SHOULDER_HALF_WIDTH_M
    return {
        "ankle": _v(-hx, 0, z_ankle), "knee": _v(-hx, 0, z_knee), "hip": _v(-hx, 0, z_hip),
        "sole": _v(-hx, 0, 0), "omph": _v(0, 0, z_omph), "xyph": _v(0, 0, z_xyph),
        "supr": _v(0, 0, z_supr), "cerv": _v(0, 0, anth.VH_STATURE_M - length("head")),
        "vertex": _v(0, 0, anth.VH_STATURE_M), "midh": _v(0, 0, z_hip),
        "sc": _v(-STERNOCLAVICULAR_HALF_WIDTH_M, 0, z_supr), "sjc": _v(-sx, 0, z_sjc),
        "elbow": _v(-sx, 0, z_elbow), "wrist": _v(-sx, 0, z_wrist),
    }


def _down(top: np.ndarray, segment: str) -> np.ndarray:
    """COM of a vertical segment whose origin landmark is ``top``."""
    return top - _v(0, 0, anth.segment_com_from_origin_m(segment))


def _bodies() -> list[_Body]:
    lm = landmarks()
    ln = anth.segment_length_m

    def box_between(a: str, b: str, wx: float, wy: float, origin: np.ndarray) -> Shape:
        c = (lm[a] + lm[b]) / 2.0 - origin
        return Shape("box", (wx, wy, float(lm[b][2] - lm[a][2])), tuple(c))

    def cyl(radius: float, length: float, gap: float = 0.01) -> Shape:
        return Shape("cylinder", (radius, length - 2 * gap), (0.0, 0.0, -length / 2))

    head_c = lm["vertex"] - _v(0, 0, HEAD_RADIUS_M) - lm["cerv"]
    pelvis_com = _down(lm["omph"], "lower_trunk")
    out = [
        _Body("pelvis", "lower_trunk", None, (), pelvis_com, pelvis_com,
              (box_between("midh", "omph", 0.30, 0.20, pelvis_com),)),
        _Body("abdomen", "mid_trunk", "pelvis", SPINE[:3], lm["omph"],
              _down(lm["xyph"], "mid_trunk"),
              (box_between("omph", "xyph", 0.28, 0.19, lm["omph"]),)),
        _Body("thorax", "upper_trunk", "abdomen", SPINE[3:], lm["xyph"],
              _down(lm["supr"], "upper_trunk"),
              (box_between("xyph", "supr", 0.30, 0.20, lm["xyph"]),)),
        _Body("head", "head", "thorax", NECK, lm["cerv"], _down(lm["vertex"], "head"),
              (Shape("sphere", (HEAD_RADIUS_M,), tuple(head_c)),)),
    ]
    foot_len = anth.segment_length_m("foot")
    for side, s in (("left", 1.0), ("right", -1.0)):
        m = np.array([s, 1.0, 1.0])     # mirror of a left-side point
        leg = [sided(j, side) for j in LEG]
        arm = [sided(j, side) for j in ARM]
        p = f"{side}_"
        foot_com = lm["ankle"] + _v(0, -geo.SOLE_HEEL_M + anth.DE_LEVA_MALE["foot"].com_pct
                                    * 1e-2 * foot_len, -geo.ANKLE_HEIGHT_M / 2)
        sole_box = Shape("box", (2 * geo.SOLE_HALF_WIDTH_M, geo.SOLE_HEEL_M + geo.SOLE_TOE_M,
                                 geo.ANKLE_HEIGHT_M),
                         (0.0, (geo.SOLE_TOE_M - geo.SOLE_HEEL_M) / 2, geo.ANKLE_HEIGHT_M / 2))
        hand_len = geo.HAND_LENGTH_M  # hand box with fingers, m (not a de Leva length)
        out += [
            _Body(p + "thigh", "thigh", "pelvis", tuple(leg[:3]), m * lm["hip"],
                  m * _down(lm["hip"], "thigh"), (cyl(geo.THIGH_RADIUS_M, ln("thigh")),)),
            _Body(p + "shank", "shank", p + "thigh", (leg[3],), m * lm["knee"],
                  m * _down(lm["knee"], "shank"), (cyl(geo.SHANK_RADIUS_M, ln("shank")),)),
            _Body(p + "foot", "foot", p + "shank", tuple(leg[4:]), m * lm["ankle"],
                  m * foot_com, (), long_axis="y"),
            _Body(p + "sole", None, p + "foot", (), m * lm["sole"], m * lm["sole"],
                  (sole_box,)),
            _Body(p + "clavicle", None, "thorax", tuple(arm[:2]), m * lm["sc"], m * lm["sc"]),
            _Body(p + "upper_arm", "upper_arm", p + "clavicle", tuple(arm[2:5]), m * lm["sjc"],
                  m * _down(lm["sjc"], "upper_arm"), (cyl(0.045, ln("upper_arm")),)),
            _Body(p + "forearm", "forearm", p + "upper_arm", tuple(arm[5:7]), m * lm["elbow"],
                  m * _down(lm["elbow"], "forearm"), (cyl(0.035, ln("forearm")),),
                  swap=True),
            _Body(p + "hand", "hand", p + "forearm", tuple(arm[7:]), m * lm["wrist"],
                  m * _down(lm["wrist"], "hand"),
                  (Shape("box", (geo.HAND_THICKNESS_M, geo.HAND_WIDTH_M, hand_len),
                         (0.0, 0.0, -hand_len / 2)),),
                  swap=True),
        ]
    return out


def _aux_owner(body: _Body) -> str:
    """The segment whose mass pays for a body's auxiliary links."""
    if body.segment is not None:
        return body.name
    if not body.name.endswith("sole"):
        return "thorax"
    assert body.parent is not None, f"{body.name} has no parent"  # a sole hangs from a foot
    return body.parent


def build_tree() -> VHTree:
    """Links (with masses solved for the COM-height compromise) and joints."""
    bodies = _bodies()
    by_name = {b.name: b for b in bodies}
    # Auxiliary links: one per joint of a chain except the last, plus aux bodies.
    aux: list[tuple[str, str, np.ndarray]] = []      # (link name, owner body, position)
    for b in bodies:
        names = [f"{j.name}_link" for j in b.chain[:-1]] + ([b.name] if b.segment is None
                                                           else [])
        aux += [(n, _aux_owner(b), b.centre_world) for n in names]
    # Mass moment correction of the aux links (kg m), independent of the trunk factor.
    extra = sum(AUX_MASS_KG * (pos[2] - by_name[o].com_world[2]) for _, o, pos in aux)
    heights = {b.segment: float(b.com_world[2]) for b in bodies if b.segment}
    f = anth.trunk_mass_factor(heights, extra_moment_kgm=extra)
    fractions = anth.mass_fractions(f)
    aux_count = {b.name: sum(1 for _, o, _ in aux if o == b.name) for b in bodies}

    links: dict[str, LinkSpec] = {}
    for b in bodies:
        for j in b.chain[:-1]:
            links[f"{j.name}_link"] = _aux_link(f"{j.name}_link", b.centre_world)
        if b.segment is None:
            links[b.name] = _aux_link(b.name, b.centre_world)
            continue
        mass = anth.VH_MASS_KG * fractions[b.segment] - AUX_MASS_KG * aux_count[b.name]
        inertia = anth.diagonal_inertia_kgm2(b.segment, mass, b.long_axis, b.swap)
        links[b.name] = LinkSpec(b.name, b.centre_world, mass, b.com_world - b.centre_world,
                                 inertia, b.shapes)
    for b in bodies:  # shapes of aux bodies (the soles' boxes)
        if b.segment is None and b.shapes:
            old = links[b.name]
            links[b.name] = LinkSpec(old.name, old.origin_world, old.mass_kg, old.com_local,
                                     old.inertia_diag_kgm2, b.shapes)

    joints: list[JointSpec] = []
    for b in bodies:
        if b.parent is None:
            continue
        if not b.chain:
            joints.append(JointSpec(f"{b.name}_joint", "fixed", b.parent, b.name, None))
            continue
        parent = b.parent
        for i, j in enumerate(b.chain):
            child = b.name if i == len(b.chain) - 1 else f"{j.name}_link"
            joints.append(JointSpec(j.name, "revolute", parent, child, j))
            parent = child
    ordered_links, ordered_joints = _depth_first(links, joints)
    return VHTree(ordered_links, ordered_joints, f, landmarks())


def _aux_link(name: str, origin: np.ndarray) -> LinkSpec:
    return LinkSpec(name, origin, AUX_MASS_KG, np.zeros(3), np.full(3, AUX_INERTIA_KGM2))


def _depth_first(links: dict[str, LinkSpec], joints: list[JointSpec]):
    children: dict[str, list[JointSpec]] = {}
    for j in joints:
        children.setdefault(j.parent, []).append(j)
    out_l: list[LinkSpec] = []
    out_j: list[JointSpec] = []

    def visit(name: str) -> None:
        out_l.append(links[name])
        for j in sorted(children.get(name, []), key=lambda x: x.name):
            out_j.append(j)
            visit(j.child)

    visit("pelvis")
    assert len(out_l) == len(links) and len(out_j) == len(joints)
    return tuple(out_l), tuple(out_j)
