"""Geometric environments: one TOML definition feeds the plant and the simple model.

An environment is a list of rigid, static surfaces (world frame, metres): ``plane`` (the
half-space below a plane: ground, the paper's slope), ``box`` (a solid box: steps,
platforms), ``wall`` (a vertical box given by its face, :meth:`WallSpec.box`) and ``rail``
(a thin horizontal bar, :meth:`RailSpec.box`). Walls and rails are boxes for everyone
downstream: :attr:`Environment.solids` lists planes and boxes, and the plant, the
patches, the start check and the swing clearance read the solids. The keys of each type
and the names of the patches they give: ``docs/studies.md``.

The plant builds collision shapes from it (:mod:`pushrec_cosim.plant`); the simple model
takes its :meth:`Environment.contact_patches`: bounded, convex, planar patches where a
limb may land (the planner puts the *whole* sole inside one). A plane's patch is a large
square (``extent_m``) clipped by every other plane's solid; a box gives its top and its
four side faces, named by the box axis of their outward normal (``step.y_minus``).

Solids standing on a patch are cut out of it: the footprint of the part of each other box
less than :data:`CLIP_HEIGHT_M` above the patch, grown by ``clearance_m`` (default
:data:`~pushrec_cosim.config.defaults.OBSTACLE_CLEARANCE_M`), split into convex pieces
``<name>#1``, ``<name>#2``... (:func:`~pushrec_cosim.geometry.polygon.subtract_convex`),
each recording its :attr:`ContactPatch.base_name` and :attr:`ContactPatch.clipped_by`.
Why the footprint is grown by the clearance only: ``docs/studies.md``.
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
from pushrec_cosim.geometry.solid import box_corners, box_slab_footprint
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
        return _unit_normal(v)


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

    def corners_world(self) -> np.ndarray:
        """(8, 3) corners of the box, m, world."""
        return box_corners(np.asarray(self.center), box_rotation(self.rpy_deg),
                           np.asarray(self.size) / 2.0)


def _unit_normal(v: Vec3) -> Vec3:
    n = math.sqrt(sum(x * x for x in v))
    if not n > 1e-9:
        raise ValueError("normal is the zero vector: give the unit normal pointing out "
                         "of the solid, e.g. (0, 0, 1) for a ground")
    if abs(n - 1.0) > _UNIT_TOL:
        raise ValueError(f"normal must be a unit vector, its norm is {n:.6g}; "
                         "divide it by its norm")
    return v


_Length = Annotated[float, Field(gt=0.0, le=MAX_EXTENT_M)]


class WallSpec(_Spec):
    """A ``wall`` surface of an environment file: a vertical slab (module docstring)."""

    name: _SurfaceName
    type: Literal["wall"]
    point: Vec3 = Field(description="middle of the face's bottom edge, m, world frame")
    normal: Vec3 = Field(description="horizontal unit normal of the face, out of the wall")
    width: _Length = Field(description="horizontal extent of the face, m")
    height: _Length = Field(description="vertical extent of the face from point, m")
    thickness: _Length = Field(default=D.WALL_THICKNESS_M, description="depth behind the face, m")
    mu: _Mu

    @field_validator("normal")
    @classmethod
    def _horizontal(cls, v: Vec3) -> Vec3:
        _unit_normal(v)
        if abs(v[2]) > _UNIT_TOL:
            raise ValueError(f"a wall is vertical: its normal must be horizontal (z = 0), "
                             f"got z = {v[2]:.6g}; use a box with rpy_deg or a plane for a "
                             "tilted surface")
        return v

    def box(self) -> BoxSpec:
        """The wall as a box (same name and mu): box x axis = ``normal``, z up."""
        n = np.asarray(self.normal, dtype=float)
        c = np.asarray(self.point, float) - 0.5 * self.thickness * n \
            + np.array([0.0, 0.0, 0.5 * self.height])
        yaw = math.degrees(math.atan2(n[1], n[0]))
        return BoxSpec(name=self.name, type="box", center=_vec(c),
                       size=(self.thickness, self.width, self.height),
                       rpy_deg=(0.0, 0.0, yaw), mu=self.mu)


class RailSpec(_Spec):
    """A ``rail`` surface of an environment file: a horizontal bar (module docstring)."""

    name: _SurfaceName
    type: Literal["rail"]
    center: Vec3 = Field(description="centre of the bar, m, world frame")
    length: _Length = Field(description="length along the bar's axis, m")
    yaw_deg: Annotated[float, Field(ge=-360.0, le=360.0)] = Field(
        default=0.0, description="direction of the bar's axis from x towards y, degrees")
    width: _Length = Field(default=D.RAIL_WIDTH_M, description="horizontal section, m")
    thickness: _Length = Field(default=D.RAIL_THICKNESS_M, description="vertical section, m")
    mu: _Mu

    def box(self) -> BoxSpec:
        """The rail as a thin box (same name and mu): box x axis along the bar, z up."""
        return BoxSpec(name=self.name, type="box", center=self.center,
                       size=(self.length, self.width, self.thickness),
                       rpy_deg=(0.0, 0.0, self.yaw_deg), mu=self.mu)


def _vec(v: np.ndarray) -> tuple[float, float, float]:
    x, y, z = (float(a) for a in v)
    return x, y, z


SurfaceSpec = Annotated[PlaneSpec | BoxSpec | WallSpec | RailSpec, Field(discriminator="type")]
#: A solid as the plant and the patches see it: walls and rails are boxes.
SolidSpec = PlaneSpec | BoxSpec
#: Patch names of a wall's box faces (box x axis = the face normal, y = right seen facing it).
_WALL_FACES = {"x_plus": "front", "x_minus": "back", "top": "top", "y_plus": "right_end",
               "y_minus": "left_end"}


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
    surfaces: tuple[PlaneSpec | BoxSpec | WallSpec | RailSpec, ...]
    file: str | None = field(default=None, compare=False)

    @property
    def solids(self) -> tuple[SolidSpec, ...]:
        """The surfaces as planes and boxes: a wall or a rail as its box (module doc)."""
        return tuple(s.box() if isinstance(s, WallSpec | RailSpec) else s
                     for s in self.surfaces)

    def contact_patches(self, extent_m: float = 5.0,
                        clearance_m: float = D.OBSTACLE_CLEARANCE_M) -> list[ContactPatch]:
        """Convex patches where a limb may land, cut by the solids on them (module doc).

        ``extent_m``: half side of a plane's square patch, m; ``clearance_m``: how far a
        patch ends from a solid standing on it, m.
        """
        return list(_contact_patches(self.surfaces, float(extent_m), float(clearance_m)))

    def surface_of(self, patch: ContactPatch) -> PlaneSpec | BoxSpec | WallSpec | RailSpec:
        """The surface (as written in the file) a patch belongs to."""
        name = (patch.base_name or patch.name).split(".")[0]
        return next(s for s in self.surfaces if s.name == name)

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
def _contact_patches(surfaces: tuple[PlaneSpec | BoxSpec | WallSpec | RailSpec, ...],
                     extent_m: float, clearance_m: float) -> tuple[ContactPatch, ...]:
    """The patches of :meth:`Environment.contact_patches`, computed once per environment.

    Their arrays are made read-only: the same patches are handed to every caller.
    """
    solids = [s.box() if isinstance(s, WallSpec | RailSpec) else s for s in surfaces]
    planes = [s for s in solids if isinstance(s, PlaneSpec)]
    boxes = [s for s in solids if isinstance(s, BoxSpec)]
    patches: list[ContactPatch] = []
    for spec, s in zip(surfaces, solids, strict=True):
        if isinstance(s, PlaneSpec):
            others = [p for p in planes if p is not s]
            patch = _plane_patch(s, others, extent_m)
            own = [] if patch is None else [patch]
        else:
            own = _box_patches(s, _WALL_FACES if isinstance(spec, WallSpec) else None)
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


def _box_patches(s: BoxSpec, face_names: dict[str, str] | None = None
                 ) -> list[ContactPatch]:
    """The top and the four sides of a box; ``face_names`` renames the faces (walls)."""
    face_names = face_names or {}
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
        patches.append(ContactPatch(f"{s.name}.{face_names.get(face, face)}", center, rot,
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
            exc, file=file, skip=("plane", "box", "wall", "rail"),  # discriminator tags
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
