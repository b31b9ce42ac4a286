"""Geometric environments: one TOML definition feeds the plant and the simple model.

An environment is a list of rigid, static surfaces (world frame, metres):

* ``plane``: the infinite half-space below a plane given by ``point`` and unit outward
  ``normal`` (level ground, the paper's 30 deg slope);
* ``box``: a solid box given by ``center``, full edge lengths ``size`` and orientation
  ``rpy_deg`` (steps, platforms, walls).

The plant builds collision shapes from it (:mod:`pushrec_cosim.plant`); the simple model
takes its :meth:`Environment.contact_patches`: bounded, convex, planar patches where a
limb may land. A plane's patch is a large square (``extent_m``) clipped by every other
plane's solid, so on Env2 the ground patch ends where the slope rises (y = 0.5 m) and the
slope patch starts there. Box faces are not clipped by other boxes (a non-convex cut); a
step touching a wall gives overlapping patches, which the planner tolerates.
"""

from __future__ import annotations

import math
import sys
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.geometry.plane import PlanarPolygon, world_to_plane
from pushrec_cosim.geometry.polygon import clip_by_halfplanes, contains_point, sort_counterclockwise
from pushrec_cosim.spec_errors import pydantic_error_to_spec_error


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

Vec3 = tuple[float, float, float]


class _Spec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class PlaneSpec(_Spec):
    """A ``plane`` surface of an environment file: the half-space below the plane."""

    name: str
    type: Literal["plane"]
    point: Vec3 = Field(description="a point of the plane, m, world frame")
    normal: Vec3 = Field(description="unit outward normal, world frame")
    mu: float = Field(ge=0.0, description="Coulomb friction coefficient")

    @field_validator("normal")
    @classmethod
    def _unit(cls, v: Vec3) -> Vec3:
        n = math.sqrt(sum(x * x for x in v))
        if abs(n - 1.0) > _UNIT_TOL:
            raise ValueError(f"normal must be a unit vector, its norm is {n:.6g}; "
                             "divide it by its norm")
        return v


class BoxSpec(_Spec):
    """A ``box`` surface of an environment file: a solid box (step, platform, wall)."""

    name: str
    type: Literal["box"]
    center: Vec3 = Field(description="box centre, m, world frame")
    size: Vec3 = Field(description="full edge lengths along the box axes, m")
    rpy_deg: Vec3 = Field(default=(0.0, 0.0, 0.0), description="roll, pitch, yaw, degrees")
    mu: float = Field(ge=0.0)

    @field_validator("size")
    @classmethod
    def _positive(cls, v: Vec3) -> Vec3:
        if min(v) <= 0.0:
            raise ValueError("every edge length must be > 0 m")
        return v


SurfaceSpec = Annotated[PlaneSpec | BoxSpec, Field(discriminator="type")]


class _EnvHeader(_Spec):
    name: str
    description: str = ""


class EnvironmentSpec(_Spec):
    """An environment file: its ``[environment]`` header and its ``[[surface]]`` list."""

    environment: _EnvHeader
    surface: list[SurfaceSpec] = Field(min_length=1)


@dataclass(frozen=True)
class ContactPatch(PlanarPolygon):
    """A bounded convex planar patch of the environment where a contact may be made.

    Attributes:
        name: ``"<surface>"`` for planes, ``"<surface>.<face>"`` for box faces.
        origin_world: a point of the patch (its centroid), m.
        rotation_world: 3x3, columns (t1, t2, n): tangent axes and the unit outward normal.
        vertices_local: (N, 2) patch polygon in the (t1, t2) axes about ``origin_world``,
            counter-clockwise seen from the normal side, m.
        mu: friction coefficient.
    """

    name: str
    origin_world: np.ndarray
    rotation_world: np.ndarray
    vertices_local: np.ndarray
    mu: float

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

    def contact_patches(self, extent_m: float = 5.0) -> list[ContactPatch]:
        """Convex patches where a limb may land (see the module docstring)."""
        planes = [s for s in self.surfaces if isinstance(s, PlaneSpec)]
        patches: list[ContactPatch] = []
        for s in self.surfaces:
            if isinstance(s, PlaneSpec):
                others = [p for p in planes if p is not s]
                patch = _plane_patch(s, others, extent_m)
                if patch is not None:
                    patches.append(patch)
            else:
                patches.extend(_box_patches(s))
        return patches

    def start_surface_mu(self, points_world=((-0.1, 0.0, 0.0), (0.1, 0.0, 0.0))) -> float:
        """Friction coefficient of the surface the VH starts on.

        The least of the patches holding the ankles' ground points (m, world; Table I), so
        that the initial contacts use the environment's own friction.
        """
        mus = [p.mu for p in self.contact_patches()
               if any(p.contains(np.asarray(x, dtype=float)) for x in points_world)]
        if not mus:
            raise StudySpecError(f"environment {self.name!r}: no surface under the start "
                                 "soles at z = 0", file=self.file,
                                 fix="add a ground plane through (0, 0, 0) with normal "
                                     "(0, 0, 1)")
        return min(mus)

    def patch(self, name: str) -> ContactPatch:
        """The contact patch named ``name`` (StudySpecError naming the others if none)."""
        for p in self.contact_patches():
            if p.name == name:
                return p
        names = ", ".join(p.name for p in self.contact_patches())
        raise StudySpecError(f"no surface named {name!r}", file=self.file, key="surface",
                             fix=f"use one of: {names}")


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


_FACES = {"top": (2, 1.0), "front": (1, 1.0), "back": (1, -1.0),
          "right": (0, 1.0), "left": (0, -1.0)}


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


def load_environment(name_or_path: str | Path) -> Environment:
    """Load ``env1``/``env2`` (shipped in ``studies/environments``) or a TOML path."""
    p = Path(name_or_path)
    if p.suffix != ".toml" and not p.exists():
        p = ENVIRONMENTS_DIR / f"{name_or_path}.toml"
    if not p.is_file():
        shipped = ", ".join(sorted(x.stem for x in ENVIRONMENTS_DIR.glob("*.toml")))
        raise StudySpecError(f"environment {str(name_or_path)!r} not found", file=str(p),
                             fix=f"give a TOML path or one of: {shipped}")
    try:
        data = tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise StudySpecError(f"not valid TOML: {exc}", file=str(p)) from None
    return parse_environment(data, file=str(p))
