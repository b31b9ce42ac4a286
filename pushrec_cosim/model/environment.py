"""Geometric environments: one TOML definition feeds the plant and the simple model.

An environment is a list of rigid, static surfaces (world frame, metres):

* ``plane``: the infinite half-space below a plane given by ``point`` and unit outward
  ``normal`` (level ground, the paper's 30 deg slope);
* ``box``: a solid box given by ``center``, full edge lengths ``size`` and orientation
  ``rpy_deg`` (steps, platforms, walls).

The plant builds collision shapes from it (:mod:`pushrec_cosim.plant`); the simple model
takes its :meth:`Environment.contact_patches`: bounded, convex, planar patches where a
limb may land (the planner puts the *whole* sole inside one). A plane's patch is a large
square (``extent_m``) clipped by every other plane's solid, so on Env2 the ground patch ends
where the slope rises (y = 0.5 m) and the slope patch starts there. A box gives its top and
its four side faces, named by the box axis of their outward normal (``step.y_minus`` faces
-y: towards a VH behind a box ahead of it; the planner offers feet only the faces whose
normal points up).

Solids standing on a patch are cut out of it: the footprint, seen along the patch normal, of
the part of each other box that lies less than a sole box's height above the patch
(:data:`CLIP_HEIGHT_M`), grown by ``clearance_m`` (default
:data:`~pushrec_cosim.config.defaults.OBSTACLE_CLEARANCE_M`). What is left is not convex;
it is split into the convex pieces beyond each footprint edge
(:func:`~pushrec_cosim.geometry.polygon.subtract_convex`), which overlap near the
footprint's corners. A patch left whole keeps its name (``ground``, ``slope``,
``step.top``); the pieces of a cut patch are ``<name>#1``, ``<name>#2``... (in the order of
the footprint edges), each recording its :attr:`ContactPatch.base_name` and the solids
that cut it (:attr:`ContactPatch.clipped_by`).

The footprint is grown by the clearance only, not by the sole: the planner already keeps
the whole sole inside a piece (why, and what the clearance covers: ``docs/studies.md``).
"""

from __future__ import annotations

import functools
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
)

from pushrec_cosim.config import defaults as D
from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.geometry.plane import PlanarPolygon, world_to_plane
from pushrec_cosim.geometry.polygon import (
    clip_by_halfplanes,
    contains_point,
    halfplanes_of_polygon,
    sort_counterclockwise,
    subtract_convex,
)
from pushrec_cosim.geometry.solid import box_slab_footprint
from pushrec_cosim.model.body_geometry import ANKLE_HEIGHT_M
from pushrec_cosim.spec_errors import path_is, pydantic_error_to_spec_error, read_toml


def environments_dir(package_file: str | Path = __file__, prefix: str | Path = sys.prefix
                     ) -> Path:
    """Folder of the shipped environments.

    ``studies/environments`` of the checkout (an editable install, the FMUs' bundle), else
    the copy a wheel installs under ``<prefix>/share/pushrec-cosim/environments``
    (``[tool.setuptools.data-files]`` of pyproject.toml).
    """
    checkout = Path(package_file).resolve().parents[2] / "studies" / "environments"
    if checkout.is_dir():
        return checkout
    return Path(prefix) / "share" / "pushrec-cosim" / "environments"


#: Folder of the environments shipped with the project (``env1``, ``env2``...).
ENVIRONMENTS_DIR = environments_dir()

_UNIT_TOL = 1e-6
#: A solid cuts a patch where it comes lower than this above the patch, m: the height of
#: the sole's collision box (the ankle height, :mod:`.body_geometry`). A solid entirely
#: higher (a table top) leaves the sole room under it.
CLIP_HEIGHT_M = ANKLE_HEIGHT_M
#: Parts of a solid closer than this to the patch plane do not cut it, m: a box whose top
#: is flush with the ground, or the box's own face, is not an obstacle on it.
_CLIP_FLUSH_M = 1e-3
#: Pieces of a cut patch smaller than this are dropped, m^2.
_MIN_PIECE_AREA_M2 = 1e-6

def _list_to_tuple(v: object) -> object:
    return tuple(v) if isinstance(v, list) else v


#: The largest coordinate or length an environment may give, m (an environment spans metres).
MAX_EXTENT_M = 1000.0
_Coord = Annotated[float, Field(ge=-MAX_EXTENT_M, le=MAX_EXTENT_M)]
#: Strict types (a string is not a number, ``true`` is not 1), TOML arrays as tuples.
Vec3 = Annotated[tuple[_Coord, _Coord, _Coord], BeforeValidator(_list_to_tuple)]
_SurfaceName = Annotated[str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_-]*$", max_length=64)]
_Mu = Annotated[float, Field(ge=0.0, le=10.0, description="Coulomb friction coefficient")]


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=True)


class PlaneSpec(_Spec):
    """A ``plane`` surface of an environment file: the half-space below the plane."""

    name: _SurfaceName
    type: Literal["plane"]
    point: Vec3 = Field(description="a point of the plane, m, world frame")
    normal: Vec3 = Field(description="unit outward normal, world frame")
    mu: _Mu

    @field_validator("normal")
    @classmethod
    def _unit(cls, v: Vec3) -> Vec3:
        n = math.sqrt(sum(x * x for x in v))
        if not n > 1e-9:
            raise ValueError("normal is the zero vector: give the unit normal pointing out "
                             "of the solid, e.g. (0, 0, 1) for a ground")
        if abs(n - 1.0) > _UNIT_TOL:
            raise ValueError(f"normal must be a unit vector, its norm is {n:.6g}; "
                             "divide it by its norm")
        return v


class BoxSpec(_Spec):
    """A ``box`` surface of an environment file: a solid box (step, platform, wall)."""

    name: _SurfaceName
    type: Literal["box"]
    center: Vec3 = Field(description="box centre, m, world frame")
    size: Vec3 = Field(description="full edge lengths along the box axes, m")
    rpy_deg: Vec3 = Field(default=(0.0, 0.0, 0.0), description="roll, pitch, yaw, degrees")
    mu: _Mu

    @field_validator("size")
    @classmethod
    def _positive(cls, v: Vec3) -> Vec3:
        if min(v) <= 0.0:
            raise ValueError("every edge length must be > 0 m")
        return v


SurfaceSpec = Annotated[PlaneSpec | BoxSpec, Field(discriminator="type")]


class _EnvHeader(_Spec):
    name: str = Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]*$", max_length=100)
    description: str = ""


class EnvironmentSpec(_Spec):
    """An environment file: its ``[environment]`` header and its ``[[surface]]`` list."""

    environment: _EnvHeader
    surface: list[SurfaceSpec] = Field(min_length=1)


@dataclass(frozen=True)
class ContactPatch(PlanarPolygon):
    """A bounded convex planar patch of the environment where a contact may be made.

    Attributes:
        name: ``"<surface>"`` for planes, ``"<surface>.<face>"`` for box faces, with
            ``"#<k>"`` appended for the k-th piece of a patch cut by solids.
        origin_world: a point of the patch (its centroid), m.
        rotation_world: 3x3, columns (t1, t2, n): tangent axes and the unit outward normal.
        vertices_local: (N, 2) patch polygon in the (t1, t2) axes about ``origin_world``,
            counter-clockwise seen from the normal side, m.
        mu: friction coefficient.
        base_name: the name of the uncut patch (``""``: ``name``).
        clipped_by: the solids (surface names) cut out of this piece.
    """

    name: str
    origin_world: np.ndarray
    rotation_world: np.ndarray
    vertices_local: np.ndarray
    mu: float
    base_name: str = ""
    clipped_by: tuple[str, ...] = ()

    def signed_distance(self, point_world: np.ndarray) -> float:
        """Distance of a point above (+) or below (-) the patch's plane, m."""
        return float(self.normal_world @ (np.asarray(point_world) - self.origin_world))

    def contains(self, point_world: np.ndarray, tol_m: float = 1e-3) -> bool:
        """True if the point is on the plane (within ``tol_m``) and inside the polygon."""
        if abs(self.signed_distance(point_world)) > tol_m:
            return False
        local = world_to_plane(self.origin_world, self.rotation_world, point_world)
        return contains_point(self.vertices_local, local, tol_m)


@dataclass(frozen=True)
class Environment:
    """A validated environment. Build it with :func:`load_environment`."""

    name: str
    description: str
    surfaces: tuple[PlaneSpec | BoxSpec, ...]
    file: str | None = field(default=None, compare=False)

    def contact_patches(self, extent_m: float = 5.0,
                        clearance_m: float = D.OBSTACLE_CLEARANCE_M) -> list[ContactPatch]:
        """Convex patches where a limb may land, cut by the solids on them (module doc).

        ``extent_m``: half side of a plane's square patch, m; ``clearance_m``: how far a
        patch ends from a solid standing on it, m.
        """
        return list(_contact_patches(self.surfaces, float(extent_m), float(clearance_m)))

    def start_surface_mu(self) -> float:
        """Friction coefficient of the surface the VH starts on.

        The least of the patches under the two start soles (Table I), so that the initial
        contacts use the environment's own friction; :class:`StudySpecError` when the start
        state is not valid (:func:`pushrec_cosim.model.start_state.check_start_state`).
        """
        from pushrec_cosim.model.start_state import check_start_state

        return check_start_state(self).mu

    def patch(self, name: str) -> ContactPatch:
        """The contact patch named ``name`` (StudySpecError naming the others if none)."""
        for p in self.contact_patches():
            if p.name == name:
                return p
        names = ", ".join(p.name for p in self.contact_patches())
        raise StudySpecError(f"no surface named {name!r}", file=self.file, key="surface",
                             fix=f"use one of: {names}")


@functools.lru_cache(maxsize=64)
def _contact_patches(surfaces: tuple[PlaneSpec | BoxSpec, ...], extent_m: float,
                     clearance_m: float) -> tuple[ContactPatch, ...]:
    """The patches of :meth:`Environment.contact_patches`, computed once per environment.

    Their arrays are made read-only: the same patches are handed to every caller.
    """
    planes = [s for s in surfaces if isinstance(s, PlaneSpec)]
    boxes = [s for s in surfaces if isinstance(s, BoxSpec)]
    patches: list[ContactPatch] = []
    for s in surfaces:
        if isinstance(s, PlaneSpec):
            others = [p for p in planes if p is not s]
            patch = _plane_patch(s, others, extent_m)
            own = [] if patch is None else [patch]
        else:
            own = _box_patches(s)
        obstacles = [b for b in boxes if b is not s]
        for p in own:
            patches.extend(clip_by_solids(p, obstacles, clearance_m))
    for p in patches:
        for a in (p.origin_world, p.rotation_world, p.vertices_local):
            a.setflags(write=False)
    return tuple(patches)


def tangent_frame(normal: np.ndarray) -> np.ndarray:
    """A right-handed rotation whose third column is ``normal``.

    t1 is the world x axis projected on the plane when possible (so level and sloped
    floors keep x = left-right), else the world y axis.
    """
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    ref = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = ref - (ref @ n) * n
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    return np.column_stack([t1, t2, n])


def _plane_patch(s: PlaneSpec, others: list[PlaneSpec], extent_m: float) -> ContactPatch | None:
    n = np.asarray(s.normal)
    rot = tangent_frame(n)
    origin = np.asarray(s.point, dtype=float)
    e = extent_m
    poly = np.array([[-e, -e], [e, -e], [e, e], [-e, e]])
    # Points of this plane inside another solid (n_o.(x - p_o) < 0) are not exposed.
    a = np.array([-(rot[:, :2].T @ np.asarray(o.normal)) for o in others]).reshape(-1, 2)
    b = np.array([float(np.asarray(o.normal) @ (origin - np.asarray(o.point))) for o in others])
    poly = clip_by_halfplanes(poly, a, b)
    if len(poly) < 3:
        return None
    centroid = poly.mean(axis=0)
    return ContactPatch(s.name, origin + rot[:, :2] @ centroid, rot, poly - centroid, s.mu)


def box_rotation(rpy_deg: Vec3) -> np.ndarray:
    """World rotation of a box from roll-pitch-yaw in degrees (R = Rz(y) Ry(p) Rx(r))."""
    r, p, y = np.radians(rpy_deg)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


#: A box's faces, named by the box axis their outward normal points along: an unrotated
#: box ahead of the VH shows it ``y_minus`` (normal -y), the face beyond is ``y_plus``.
_FACES = {"top": (2, 1.0), "y_plus": (1, 1.0), "y_minus": (1, -1.0),
          "x_plus": (0, 1.0), "x_minus": (0, -1.0)}


def _box_patches(s: BoxSpec) -> list[ContactPatch]:
    rot_box = box_rotation(s.rpy_deg)
    half = np.asarray(s.size) / 2.0
    patches = []
    for face, (axis, sign) in _FACES.items():
        n = sign * rot_box[:, axis]
        rot = tangent_frame(n)
        center = np.asarray(s.center) + sign * half[axis] * rot_box[:, axis]
        corners = []
        others = [i for i in range(3) if i != axis]
        for c0, c1 in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            a, b = others
            off = c0 * half[a] * rot_box[:, a] + c1 * half[b] * rot_box[:, b]
            corners.append(off @ rot[:, :2])
        patches.append(ContactPatch(f"{s.name}.{face}", center, rot,
                                    sort_counterclockwise(np.array(corners)), s.mu))
    return patches


def clip_by_solids(patch: ContactPatch, boxes: list[BoxSpec],
                   clearance_m: float = D.OBSTACLE_CLEARANCE_M) -> list[ContactPatch]:
    """The convex pieces of ``patch`` left by the boxes standing on it (module docstring).

    ``[patch]`` itself when no box cuts it; a single piece keeps the patch's name, several
    are named ``<name>#1``, ``<name>#2``...
    """
    pieces: list[tuple[np.ndarray, tuple[str, ...]]] = [(patch.vertices_local, ())]
    for box in boxes:
        fp = box_slab_footprint(np.asarray(box.center), box_rotation(box.rpy_deg),
                                np.asarray(box.size) / 2.0, patch.origin_world,
                                patch.rotation_world, _CLIP_FLUSH_M, CLIP_HEIGHT_M)
        if len(fp) < 3:
            continue
        a, b = halfplanes_of_polygon(fp)
        b = b + clearance_m  # each edge moved out: a superset of the footprint grown
        cut: list[tuple[np.ndarray, tuple[str, ...]]] = []
        for poly, by in pieces:
            parts = subtract_convex(poly, a, b, _MIN_PIECE_AREA_M2)
            if len(parts) == 1 and parts[0] is poly:
                cut.append((poly, by))
            else:
                cut.extend((q, (*by, box.name)) for q in parts)
        pieces = cut
    if len(pieces) == 1 and not pieces[0][1]:
        return [patch]
    # a piece inside another adds nothing (the first of equal pieces is kept)
    hp = [halfplanes_of_polygon(q) for q, _ in pieces]

    def inside(i: int, j: int) -> bool:  # piece i inside piece j
        return bool(np.all(pieces[i][0] @ hp[j][0].T <= hp[j][1] + 1e-9))

    kept = [pieces[i] for i in range(len(pieces))
            if not any(j != i and inside(i, j) and (j < i or not inside(j, i))
                       for j in range(len(pieces)))]
    base = patch.base_name or patch.name
    out = []
    r2 = patch.rotation_world[:, :2]
    for k, (q, by) in enumerate(kept, start=1):
        centroid = q.mean(axis=0)
        name = base if len(kept) == 1 else f"{base}#{k}"
        out.append(ContactPatch(name, patch.origin_world + r2 @ centroid,
                                patch.rotation_world, q - centroid, patch.mu, base,
                                tuple(dict.fromkeys(by))))
    return out


def parse_environment(data: dict, file: str | None = None) -> Environment:
    """Validate a parsed TOML mapping; raise :class:`StudySpecError` naming file and key."""
    try:
        spec = EnvironmentSpec.model_validate(data)
    except ValidationError as exc:
        raise pydantic_error_to_spec_error(
            exc, file=file, skip=("plane", "box"),  # discriminator tags: not user keys
            fix="see studies/environments/env2.toml for the format") from None
    names = [s.name for s in spec.surface]
    if len(set(names)) != len(names):
        raise StudySpecError("surface names must be unique", file=file, key="surface.name")
    return Environment(spec.environment.name, spec.environment.description,
                       tuple(spec.surface), file)


def load_environment(name_or_path: str | Path, check_start: bool = True) -> Environment:
    """Load ``env1``/``env2`` (shipped in ``studies/environments``) or a TOML path.

    ``check_start``: refuse an environment the VH cannot start standing in
    (:func:`pushrec_cosim.model.start_state.check_start_state`).
    """
    p = Path(name_or_path)
    if p.suffix != ".toml" and not path_is(p):
        p = ENVIRONMENTS_DIR / f"{name_or_path}.toml"
    if not path_is(p, "is_file"):
        shipped = ", ".join(sorted(x.stem for x in ENVIRONMENTS_DIR.glob("*.toml")))
        raise StudySpecError(f"environment {str(name_or_path)!r} not found", file=str(p),
                             fix=f"give a TOML path or one of: {shipped}")
    data = read_toml(p, "environment file")
    env = parse_environment(data, file=str(p))
    if check_start:
        from pushrec_cosim.model.start_state import check_start_state

        check_start_state(env)
    return env
