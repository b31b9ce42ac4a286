r"""Can the VH start standing in an environment? One validation, run when it is loaded.

The VH starts upright (:mod:`.vh`) with both soles flat on z = 0, the ankles' sole frames
at (-0.1, 0, 0) and (0.1, 0, 0) (:mod:`.body_geometry`, paper Table I). An environment is
refused (:class:`StudySpecError` naming the file, the surface's key and the fix) when:

1. a start sole is not supported: no patch holds its ankle point, or the patch under it
   does not face up (``n_z <= MIN_SUPPORT_NORMAL_Z``: a ground upside down, a slope), has
   ``mu = 0``, or does not hold the sole's four corners within :data:`SUPPORT_TOL_M` of
   its plane (tilted, too small);
2. the VH's start volume is inside a plane's solid (a plane facing down under the VH, a
   slope rising into it) or intersects a box (:func:`start_volume`: the box bounding the
   standing VH's collision shapes).

Why ``n_z > 0.9`` (25.8 deg): the start surface must face up, and 0.9 tells a ground (any
level or nearly level floor) from a sloped plane like the paper's 30 deg slope (0.866), a
wall (0) and a ceiling (< 0), so the message names the surface and its fault. The flatness
test (corners within 5 mm) is the stricter bound on tilt (under 2 deg over a 0.22 m sole):
the plant starts the soles flat on z = 0, and a tilted support would hold them inside it.

Zero or non-finite normals never get here: the environment parser refuses them.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.geometry.solid import boxes_overlap
from pushrec_cosim.model import body_geometry as bg
from pushrec_cosim.model.environment import (
    BoxSpec,
    ContactPatch,
    Environment,
    PlaneSpec,
    RailSpec,
    WallSpec,
    box_rotation,
)

#: A start support is a patch whose normal has a z component above this (module docstring).
MIN_SUPPORT_NORMAL_Z = 0.9
#: A sole corner rests on a patch within this distance of its plane, m.
SUPPORT_TOL_M = 0.005
#: A solid may touch the start volume by this much (a ground under the soles), m.
VOLUME_TOL_M = 0.001


@dataclass(frozen=True)
class StartState:
    """A valid start: the patches under the soles and the friction the VH starts with.

    Attributes:
        supports: ``{limb: patch name}`` under each start sole.
        mu: the least friction coefficient of those patches.
    """

    supports: dict[str, str]
    mu: float


#: The start sole frames (ankles projected on the soles), world, m.
START_ANKLES_WORLD = {"left_foot": bg.ANKLE_LEFT_WORLD_M, "right_foot": bg.ANKLE_RIGHT_WORLD_M}


def start_sole_corners(ankle_world: np.ndarray) -> np.ndarray:
    """(4, 3) corners of a start sole whose frame is at ``ankle_world``, world, m (flat)."""
    sole = bg.sole_rectangle_local()
    return np.column_stack([sole + ankle_world[:2], np.full(len(sole), ankle_world[2])])


@functools.cache
def start_volume() -> tuple[np.ndarray, np.ndarray]:
    """``(lower, upper)`` corners (m, world) of the box bounding the standing VH.

    The collision shapes of every link at the standing posture (:mod:`.urdf_builder`: link
    axes are the world's there), so it spans the arms, the soles and the head (z from 0 to
    the stature).
    """
    from pushrec_cosim.model.urdf_builder import build_tree

    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for link in build_tree().links:
        for shape in link.shapes:
            c = link.origin_world + np.asarray(shape.xyz, dtype=float)
            if shape.kind == "box":
                half = np.asarray(shape.size, dtype=float) / 2.0
            elif shape.kind == "cylinder":
                half = np.array([shape.size[0], shape.size[0], shape.size[1] / 2.0])
            else:
                half = np.full(3, shape.size[0])
            lo, hi = np.minimum(lo, c - half), np.maximum(hi, c + half)
    lo[2] = max(lo[2], 0.0)  # soles on z = 0
    return lo, hi


def check_start_state(env: Environment) -> StartState:
    """Validate the VH's start in ``env`` (module docstring); the supports and their mu."""
    keys = {s.name: f"surface[{i}]" for i, s in enumerate(env.surfaces)}
    # boxes first: a box on the VH also cuts the ground under its soles out
    _check_volume(env, keys, BoxSpec)
    patches = env.contact_patches()
    supports, mus = {}, []
    for limb, ankle in START_ANKLES_WORLD.items():
        patch = _support(env, keys, limb, ankle, patches)
        supports[limb] = patch.name
        mus.append(patch.mu)
    _check_volume(env, keys, PlaneSpec)
    return StartState(supports, min(mus))


def _key(env: Environment, keys: dict[str, str], patch: ContactPatch, field: str) -> str:
    """The dotted key of a field of a patch's surface.

    ``position``: a plane's ``point`` or a box's ``center``; ``normal`` of a box: its
    ``rpy_deg``.
    """
    name = (patch.base_name or patch.name).split(".")[0]
    spec = next((s for s in env.surfaces if s.name == name), None)
    if spec is None:
        return "surface"
    if field == "position":
        field = "point" if isinstance(spec, PlaneSpec | WallSpec) else "center"
    elif field == "normal" and isinstance(spec, BoxSpec):
        field = "rpy_deg"
    elif field == "normal" and isinstance(spec, RailSpec):
        field = "yaw_deg"
    return f"{keys[name]}.{field}"


def _check_volume(env: Environment, keys: dict[str, str], kind: type) -> None:
    lo, hi = start_volume()
    centre, half = (lo + hi) / 2.0, (hi - lo) / 2.0
    corners = centre + np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1)
                                 for sz in (-1, 1)]) * half
    for written, s in zip(env.surfaces, env.solids, strict=True):  # walls, rails: boxes
        key = keys[s.name]
        if not isinstance(s, kind):
            continue
        if isinstance(s, PlaneSpec):
            n = np.asarray(s.normal)
            depth = -float(np.min((corners - np.asarray(s.point)) @ n))
            if depth <= VOLUME_TOL_M:
                continue
            if n[2] < 0.0 and float(n @ (centre - np.asarray(s.point))) < 0.0:
                raise StudySpecError(
                    f"plane {s.name!r} faces downwards (normal z = {n[2]:.3g}) and its "
                    "solid, above it, holds the VH's start volume", file=env.file,
                    key=f"{key}.normal",
                    fix="the normal points out of the solid: use (0, 0, 1) for a ground")
            raise StudySpecError(
                f"the VH's start volume is {depth:.3f} m inside the solid of plane "
                f"{s.name!r}", file=env.file, key=f"{key}.point",
                fix=f"move the plane out of x {lo[0]:.2f}..{hi[0]:.2f}, y {lo[1]:.2f}.."
                    f"{hi[1]:.2f}, z 0..{hi[2]:.2f} m (the standing VH)")
        elif isinstance(s, BoxSpec) and boxes_overlap(
                centre, np.eye(3), half, np.asarray(s.center), box_rotation(s.rpy_deg),
                np.asarray(s.size) / 2.0, VOLUME_TOL_M):
            where = "point" if isinstance(written, WallSpec) else "center"
            raise StudySpecError(
                f"{written.type} {s.name!r} intersects the VH's start volume (x "
                f"{lo[0]:.2f}..{hi[0]:.2f}, y {lo[1]:.2f}..{hi[1]:.2f}, z 0..{hi[2]:.2f} m)",
                file=env.file, key=f"{key}.{where}",
                fix=f"move or shrink the {written.type} out of that volume")


def _support(env: Environment, keys: dict[str, str], limb: str, ankle: np.ndarray,
             patches: list[ContactPatch]) -> ContactPatch:
    corners = start_sole_corners(ankle)
    under = [p for p in patches if p.contains(ankle, SUPPORT_TOL_M)]
    x, y, z = (float(c) for c in ankle)
    where = f"the {limb.replace('_', ' ')}'s start sole (ankle at ({x:g}, {y:g}, {z:g}) m)"
    for p in under:
        if (p.normal_world[2] > MIN_SUPPORT_NORMAL_Z and p.mu > 0.0
                and all(p.contains(c, SUPPORT_TOL_M) for c in corners)):
            return p
    if not under:
        near = _nearest(patches, ankle)
        text = "" if near is None else (f": {near[1].name!r} is {abs(near[0]):.3f} m "
                                        f"{'above' if near[0] > 0 else 'below'} it")
        key = "surface" if near is None else _key(env, keys, near[1], "position")
        raise StudySpecError(f"no surface under {where}{text}", file=env.file, key=key,
                             fix="the VH starts with its soles on z = 0: add a ground "
                                 "plane through (0, 0, 0) with normal (0, 0, 1) or a box "
                                 "whose top is there")
    p = under[0]
    if p.normal_world[2] <= MIN_SUPPORT_NORMAL_Z:
        raise StudySpecError(
            f"{p.name!r} under {where} does not face up (normal z = "
            f"{p.normal_world[2]:.3g} <= {MIN_SUPPORT_NORMAL_Z})", file=env.file,
            key=_key(env, keys, p, "normal"),
            fix="the start surface must be level: normal (0, 0, 1)")
    if p.mu <= 0.0:
        raise StudySpecError(f"{p.name!r} under {where} has no friction (mu = 0)",
                             file=env.file, key=_key(env, keys, p, "mu"),
                             fix="give the start surface mu > 0, e.g. 0.8")
    gap = max(abs(p.signed_distance(c)) for c in corners)
    if gap > SUPPORT_TOL_M:
        raise StudySpecError(
            f"{p.name!r} is not level under {where}: a sole corner is {gap * 1e3:.0f} mm "
            f"off its plane (> {SUPPORT_TOL_M * 1e3:.0f} mm; the soles start flat on "
            "z = 0)", file=env.file, key=_key(env, keys, p, "normal"),
            fix="the start surface must be level: normal (0, 0, 1)")
    both = np.vstack([start_sole_corners(a) for a in START_ANKLES_WORLD.values()])
    lo, hi = both.min(axis=0), both.max(axis=0)
    raise StudySpecError(
        f"{p.name!r} does not hold the whole of {where}: a sole corner is off its edge",
        file=env.file, key=_key(env, keys, p, "position"),
        fix=f"make the start surface cover x from {lo[0]:g} to {hi[0]:g} m and y from "
            f"{lo[1]:g} to {hi[1]:g} m at z = 0")


def _nearest(patches: list[ContactPatch], ankle: np.ndarray
             ) -> tuple[float, ContactPatch] | None:
    """The upward patch nearest above or below the ankle: (its height over it, m; it)."""
    best: tuple[float, ContactPatch] | None = None
    for p in patches:
        n = p.normal_world
        if n[2] <= 0.5:
            continue
        dz = float(n @ (p.origin_world - ankle) / n[2])  # plane height over the ankle
        if p.contains(ankle + np.array([0.0, 0.0, dz]), SUPPORT_TOL_M) and (
                best is None or abs(dz) < abs(best[0])):
            best = (dz, p)
    return best
