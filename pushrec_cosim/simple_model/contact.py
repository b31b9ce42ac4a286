r"""Contact surfaces of the simple model and the linear constraints on their wrenches.

A contact surface is a convex planar polygon with a frame: origin ``O`` (a point of the
plane, e.g. the ankle projected on the sole), rotation ``R = (t1 t2 n)`` (tangent axes and
the unit normal pointing out of the environment, into the body), the polygon ``V`` in the
(t1, t2) coordinates about ``O`` (counter-clockwise seen from the normal side), a friction
coefficient ``mu``, a maximal normal force ``f_max`` (N) and a contact model. The wrench
``W_i = (f_i, tau_i)`` is in the world frame, ``tau_i`` about ``O_i`` (N, N m); in the
contact frame the centre of pressure is ``COP = (-tau_y / f_z, tau_x / f_z)``.

Linear constraints ``A W <= b``, written in the contact frame and mapped to the world by
``A_world = A_local blockdiag(R^t, R^t)``, for either model (``model``):

``"corners"`` (default): the **exact contact wrench cone** of the polygon: point contacts
at its vertices, each in the project's inner friction pyramid with ``k`` facets
(``n_facets``, ``u_j . f_t <= mu cos(pi/k) f_z``), in face form (:mod:`.wrench_cone`: 16
rows for a rectangle with k = 4, Caron, Pham, Nakamura 2015), plus ``-f_z <= 0`` and
``f_z <= f_max``, the bound on the *total* normal force (feet: ``m g``). Valid on any
orientation of the contact.

``"torsion"`` (an option, the paper's form): 1. the k-facet pyramid on the total force;
2. the COP in the polygon (edge half-planes times ``f_z``) and ``-f_z <= 0``;
3. ``f_z <= f_max``; 4. the paper's torsion bound ``|tau_COP| <= alpha mu f_z`` by the
sufficient condition ``|tau_z| + mu ||tau_t|| <= alpha mu f_z`` (since
``|x f_y - y f_x| <= mu ||tau_t||``), linearised conservatively over k directions
(2k rows). ``alpha`` is a length (m); ``None`` takes
:func:`.wrench_cone.torsion_length` of the polygon (0.110 m for the VH's sole), ``inf``
drops the rows. This model is not the exact cone: with a tilted contact it admits
wrenches the corners cannot give (and without torsion rows its static region can be
unbounded); it is kept to compare with the paper's formulation. The derivation:
``docs/planner.md``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from pushrec_cosim.config.constants import GRAVITY_MPS2, VH_MASS_KG
from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.geometry.plane import PlanarPolygon
from pushrec_cosim.geometry.polygon import halfplanes_of_polygon, signed_area
from pushrec_cosim.model.environment import ContactPatch
from pushrec_cosim.simple_model.wrench_cone import (
    corner_cone_faces_local,
    corner_generators_local,
    torsion_length,
)

#: Default torsion length of the ``"torsion"`` model: ``None``, derived from the polygon
#: (:func:`.wrench_cone.torsion_length`), m.
DEFAULT_ALPHA: float | None = None
#: Default number of facets of the linearised friction cone.
DEFAULT_FACETS = 4
#: Contact models (module docstring); the default is the exact cone.
CONTACT_MODELS = ("corners", "torsion")
DEFAULT_MODEL = "corners"


@dataclass(frozen=True)
class ContactSurface(PlanarPolygon):
    """A planar convex contact surface (see the module docstring for the conventions).

    Attributes:
        name: label used in results.
        origin_world: (3,) origin O of the contact frame, m; torques are about it.
        rotation_world: (3, 3) columns (t1, t2, n), n the unit normal into the body.
        vertices_local: (N, 2) convex polygon about O in the (t1, t2) axes, CCW, m.
        mu: friction coefficient (as used: e.g. already scaled by a friction fraction).
        f_max: maximal total normal force, N (``inf``: no bound).
        alpha: torsion length of the ``"torsion"`` model, m (``None``: derived from the
            polygon, ``inf``: no torsion rows); must be ``None`` for ``"corners"``.
        n_facets: number of facets of the friction pyramid (>= 3).
        model: ``"corners"`` (exact cone, default) or ``"torsion"``.
    """

    name: str
    origin_world: np.ndarray
    rotation_world: np.ndarray
    vertices_local: np.ndarray
    mu: float
    f_max: float = math.inf
    alpha: float | None = DEFAULT_ALPHA
    n_facets: int = DEFAULT_FACETS
    model: str = DEFAULT_MODEL
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        o = np.asarray(self.origin_world, dtype=float)
        r = np.asarray(self.rotation_world, dtype=float)
        v = np.asarray(self.vertices_local, dtype=float)
        object.__setattr__(self, "origin_world", o)
        object.__setattr__(self, "rotation_world", r)
        object.__setattr__(self, "vertices_local", v)
        key = f"contact {self.name!r}"
        if o.shape != (3,) or not np.all(np.isfinite(o)):
            raise StudySpecError("origin must be 3 finite numbers (m)", key=key,
                                 fix=f"got {o.tolist()}")
        if r.shape != (3, 3) or not np.allclose(r.T @ r, np.eye(3), atol=1e-6):
            raise StudySpecError("rotation must be a 3x3 rotation matrix (t1 t2 n)", key=key,
                                 fix="use environment.tangent_frame(normal)")
        if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3 or not np.all(np.isfinite(v)):
            raise StudySpecError("the polygon needs at least 3 finite (x, y) vertices",
                                 key=key, fix="give vertices_local as an (N, 2) array")
        if signed_area(v) <= 1e-8:
            raise StudySpecError(
                f"the contact polygon has zero or negative area ({signed_area(v):.3g} m^2)",
                key=key, fix="give a convex polygon with non-zero area, counter-clockwise")
        if not (self.mu >= 0.0 and math.isfinite(self.mu)):
            raise StudySpecError("mu must be finite and >= 0", key=key, fix=f"got {self.mu}")
        if not self.f_max > 0.0:
            raise StudySpecError("f_max must be > 0 N", key=key, fix=f"got {self.f_max}")
        if self.model not in CONTACT_MODELS:
            raise StudySpecError(f"unknown contact model {self.model!r}", key=key,
                                 fix=f"use one of: {', '.join(CONTACT_MODELS)}")
        if self.alpha is not None and self.model != "torsion":
            raise StudySpecError("alpha (a torsion length) applies to model='torsion' only",
                                 key=key, fix="leave alpha None for the exact cone")
        if self.alpha is not None and not self.alpha >= 0.0:
            raise StudySpecError("alpha must be >= 0 m (inf: no torsion rows; or None)",
                                 key=key, fix=f"got {self.alpha}")
        if int(self.n_facets) != self.n_facets or self.n_facets < 3:
            raise StudySpecError("n_facets must be an integer >= 3", key=key,
                                 fix=f"got {self.n_facets}")

    @property
    def alpha_used(self) -> float | None:
        """The torsion length the ``"torsion"`` model uses, m (None for ``"corners"``)."""
        if self.model != "torsion":
            return None
        if self.alpha is None:
            return torsion_length(self.vertices_local, self.mu, self.n_facets)
        return float(self.alpha)

    def constraints_local(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, b) on the wrench in the contact frame, ``A (f, tau) <= b``."""
        if "local" not in self._cache:
            self._cache["local"] = wrench_constraints_local(
                self.vertices_local, self.mu, self.f_max, self.n_facets, self.model,
                self.alpha_used)
        return self._cache["local"]

    def corner_forces_world(self) -> tuple[np.ndarray, np.ndarray]:
        """The exact cone's generators as unit-intensity corner forces, world axes.

        Returns ``(offsets, forces)``, each (N k, 3), vertex-major: the corner's offset from
        the origin (m) and the pyramid edge's force (N per unit intensity), one row per
        generator of :func:`.wrench_cone.corner_generators_local`. Cached.
        """
        if "corner_forces" not in self._cache:
            g = _generators(tuple(map(tuple, self.vertices_local)), float(self.mu),
                            int(self.n_facets))
            n = len(self.vertices_local)
            corners = np.repeat(np.column_stack([self.vertices_local, np.zeros(n)]),
                                len(g) // n, axis=0)
            r = self.rotation_world
            self._cache["corner_forces"] = (corners @ r.T, g[:, :3] @ r.T)
        return self._cache["corner_forces"]

    def to_json(self, digits: int = 6) -> dict:
        """What the planner used, JSON-compatible, lengths rounded to ``10^-digits`` m.

        ``from_json`` gives the surface back (its constraints to the rounding).
        """
        def r(x: np.ndarray) -> list:
            return np.round(np.asarray(x, float), digits).tolist()

        return {"name": self.name, "origin": r(self.origin_world),
                "rotation": r(self.rotation_world), "vertices": r(self.vertices_local),
                "mu": round(float(self.mu), digits),
                "f_max": None if not math.isfinite(self.f_max) else round(self.f_max, 3),
                "model": self.model, "n_facets": int(self.n_facets),
                "alpha": None if self.alpha_used is None else round(self.alpha_used, digits)}

    @classmethod
    def from_json(cls, d: dict) -> ContactSurface:
        """The surface of :meth:`to_json` (the rotation re-orthonormalised)."""
        u, _, vt = np.linalg.svd(np.asarray(d["rotation"], float))
        model = d.get("model", DEFAULT_MODEL)
        return cls(d["name"], np.asarray(d["origin"], float), u @ vt,
                   np.asarray(d["vertices"], float), float(d["mu"]),
                   math.inf if d.get("f_max") is None else float(d["f_max"]),
                   d.get("alpha") if model == "torsion" else None,
                   int(d.get("n_facets", DEFAULT_FACETS)), model)

    def constraints_world(self) -> tuple[np.ndarray, np.ndarray]:
        """(A, b) on the world-frame wrench ``W = (f, tau about O)``: ``A W <= b``."""
        if "world" not in self._cache:
            a, b = self.constraints_local()
            rt = self.rotation_world.T
            blk = np.zeros((6, 6))
            blk[:3, :3] = rt
            blk[3:, 3:] = rt
            self._cache["world"] = (a @ blk, b)
        return self._cache["world"]


@functools.lru_cache(maxsize=64)
def _generators(vertices: tuple, mu: float, n_facets: int) -> np.ndarray:
    """:func:`.wrench_cone.corner_generators_local`, cached by the polygon (read-only).

    The planner makes a new surface for every candidate P of the same foot or hand.
    """
    g = corner_generators_local(np.array(vertices), mu, n_facets)
    g.setflags(write=False)
    return g


def stacked_constraints(contacts: Sequence[ContactSurface], scale: float = 1.0
                        ) -> tuple[np.ndarray, np.ndarray]:
    """(A, b) of all contacts on the stacked wrench vector (W_1, ..., W_n), world frame.

    ``scale`` multiplies the wrench variables (e.g. ``m g`` when the unknowns are wrenches
    in units of body weight): ``A (scale w) <= b``.
    """
    n = len(contacts)
    rows, rhs = [], []
    for i, c in enumerate(contacts):
        a, b = c.constraints_world()
        blk = np.zeros((len(a), 6 * n))
        blk[:, 6 * i:6 * i + 6] = a * scale
        rows.append(blk)
        rhs.append(b)
    return np.vstack(rows), np.concatenate(rhs)


def wrench_constraints_local(vertices: np.ndarray, mu: float, f_max: float = math.inf,
                             n_facets: int = DEFAULT_FACETS, model: str = DEFAULT_MODEL,
                             alpha: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Rows of the module docstring for a local wrench (fx, fy, fz, tx, ty, tz).

    ``alpha`` (m) is used by the ``"torsion"`` model only (``None`` or ``inf``: no torsion
    rows here; :class:`ContactSurface` resolves ``None`` to the derived length first).
    """
    if model == "corners":
        faces = corner_cone_faces_local(vertices, mu, n_facets)
        rows = [faces, np.array([[0, 0, -1.0, 0, 0, 0]])]
        rhs = [np.zeros(len(faces)), np.zeros(1)]
        if math.isfinite(f_max):
            rows.append(np.array([[0, 0, 1.0, 0, 0, 0]]))
            rhs.append(np.array([float(f_max)]))
        return np.vstack(rows), np.concatenate(rhs)
    if model != "torsion":
        raise ValueError(f"unknown contact model {model!r} (use one of {CONTACT_MODELS})")
    return torsion_constraints_local(vertices, mu, f_max, alpha, n_facets)


def torsion_constraints_local(vertices: np.ndarray, mu: float, f_max: float = math.inf,
                              alpha: float | None = None, n_facets: int = DEFAULT_FACETS
                              ) -> tuple[np.ndarray, np.ndarray]:
    """Rows 1-4 of the ``"torsion"`` model (module docstring).

    No row 4 when ``alpha`` is ``None`` or infinite.
    """
    k = int(n_facets)
    rows: list[np.ndarray] = []
    rhs: list[float] = []
    c = math.cos(math.pi / k)
    for j in range(k):  # 1. friction pyramid
        th = 2.0 * math.pi * j / k
        rows.append(np.array([math.cos(th), math.sin(th), -mu * c, 0, 0, 0]))
        rhs.append(0.0)
    ae, be = halfplanes_of_polygon(vertices)  # 2. COP in polygon
    for (ax, ay), bb in zip(ae, be, strict=True):
        rows.append(np.array([0, 0, -bb, ay, -ax, 0]))
        rhs.append(0.0)
    rows.append(np.array([0, 0, -1.0, 0, 0, 0]))
    rhs.append(0.0)
    if math.isfinite(f_max):  # 3. normal force bound
        rows.append(np.array([0, 0, 1.0, 0, 0, 0]))
        rhs.append(float(f_max))
    if alpha is not None and math.isfinite(alpha):  # 4. torsion
        g = mu / c
        for j in range(k):
            th = 2.0 * math.pi * j / k + math.pi / k
            for s in (1.0, -1.0):
                rows.append(np.array([0, 0, -alpha * mu, g * math.cos(th), g * math.sin(th), s]))
                rhs.append(0.0)
    return np.array(rows, dtype=float), np.array(rhs, dtype=float)


def sole_contact(name: str, ankle_world: np.ndarray, rotation_world: np.ndarray,
                 sole_local: np.ndarray, mu: float, f_max: float,
                 alpha: float | None = DEFAULT_ALPHA, n_facets: int = DEFAULT_FACETS,
                 model: str = DEFAULT_MODEL) -> ContactSurface:
    """A foot sole whose frame origin is the ankle projected on the sole plane."""
    return ContactSurface(name, np.asarray(ankle_world, float), np.asarray(rotation_world, float),
                          np.asarray(sole_local, float), mu, f_max, alpha, n_facets, model)


def contact_on_patch(name: str, patch: ContactPatch, position_world: np.ndarray,
                     sole_local: np.ndarray, f_max: float, alpha: float | None = DEFAULT_ALPHA,
                     n_facets: int = DEFAULT_FACETS, model: str = DEFAULT_MODEL
                     ) -> ContactSurface:
    """A sole flat on an environment patch at ``position_world`` (frame: the patch's)."""
    return ContactSurface(name, np.asarray(position_world, float), patch.rotation_world,
                          np.asarray(sole_local, float), patch.mu, f_max, alpha, n_facets,
                          model)


def table1_contacts(mass_kg: float = VH_MASS_KG, g: float = GRAVITY_MPS2,
                    alpha: float | None = DEFAULT_ALPHA, n_facets: int = DEFAULT_FACETS,
                    model: str = DEFAULT_MODEL) -> list[ContactSurface]:
    """The paper's Table I contacts: both soles flat on level ground, mu = 0.8, f_max = m g.

    Returned as ``[left, right]``.
    """
    from pushrec_cosim.model import body_geometry as bg

    sole = bg.sole_rectangle_local()
    return [sole_contact("left_foot", bg.ANKLE_LEFT_WORLD_M, np.eye(3), sole, 0.8,
                         mass_kg * g, alpha, n_facets, model),
            sole_contact("right_foot", bg.ANKLE_RIGHT_WORLD_M, np.eye(3), sole, 0.8,
                         mass_kg * g, alpha, n_facets, model)]
