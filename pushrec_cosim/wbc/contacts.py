"""Contact wrench parameterisation: sole corner forces in linearised friction cones.

Choice (documented for the whole controller): each established sole contact is a surface
contact represented by **one force at each of the four sole corners**, and each corner
force is a non-negative combination of the four edges of the friction pyramid inscribed in
the Coulomb cone,

    f_i = sum_j lambda_ij g_j,   g_j = (n + mu t_j) / |n + mu t_j|,
    t_j in {t1, -t1, t2, -t2},   lambda_ij >= 0.

So the only inequality on the contact variables is ``lambda >= 0`` (simple bounds, cheap
for the QP solver), the friction pyramid (4 facets, inscribed: never admits a force the
true cone forbids) holds at each corner, and the centre of pressure of the sole is
automatically inside the sole rectangle (a positive combination of corner forces), which
is the COP constraint. Unilaterality is ``n . f_i >= 0``.

The wrench of one contact is given at the sole frame origin, world axes
(force N, torque about the origin N m): ``w = G lambda`` with ``G`` (6, 16).

A hand contact (issue 18) is the same with the palm's rectangle
(:func:`pushrec_cosim.model.hand.palm_rectangle_local`, 0.080 x 0.072 m about the palm
frame's origin) in place of the sole's: :attr:`SupportSurface.patch` says which.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import numpy.typing as npt

from pushrec_cosim.geometry.polygon import inset_rectangle
from pushrec_cosim.model.body_geometry import sole_rectangle_local
from pushrec_cosim.model.hand import palm_rectangle_local

#: Number of pyramid edges per corner and of corners per sole.
N_EDGES = 4
N_CORNERS = 4
N_RAYS = N_EDGES * N_CORNERS
#: The contact rectangles in their frames, (4, 2) m: a sole, a palm.
PATCH_RECTANGLES = {"sole": sole_rectangle_local(), "palm": palm_rectangle_local()}


@dataclass(frozen=True)
class SupportSurface:
    """The surface an established sole contact lies on, and the COP margin kept on it.

    The whole-body controller's view of a contact: the sole's pose comes from the
    kinematics. (The simple model's contact, with its pose, polygon and wrench constraints,
    is :class:`pushrec_cosim.simple_model.contact.ContactSurface`.)

    Attributes:
        normal_world: (3,) unit outward normal of the surface, world frame.
        mu: Coulomb friction coefficient (dimensionless, >= 0).
        cop_margin_m: the corner forces act at the sole corners moved this far inwards
            (m, >= 0), so that the centre of pressure stays at least this far inside the
            sole edges (0: the paper's COP anywhere in the sole).
        patch: the contact rectangle, a key of :data:`PATCH_RECTANGLES` (``"sole"``;
            ``"palm"`` for a hand).
    """

    normal_world: tuple[float, float, float] = (0.0, 0.0, 1.0)
    mu: float = 0.8
    cop_margin_m: float = 0.0
    patch: str = "sole"

    def __post_init__(self) -> None:
        n = np.asarray(self.normal_world, dtype=float)
        if n.shape != (3,) or not np.all(np.isfinite(n)) or abs(np.linalg.norm(n) - 1) > 1e-6:
            raise ValueError("normal_world must be a finite unit 3-vector, "
                             f"got {self.normal_world}")
        if not (np.isfinite(self.mu) and self.mu >= 0.0):
            raise ValueError(f"mu must be finite and >= 0, got {self.mu}")
        if self.patch not in PATCH_RECTANGLES:
            raise ValueError(f"patch must be one of {sorted(PATCH_RECTANGLES)}, got "
                             f"{self.patch!r}")
        half = float(np.ptp(PATCH_RECTANGLES[self.patch], axis=0).min()) / 2
        if not (0.0 <= self.cop_margin_m < half):
            raise ValueError(f"cop_margin_m must be in [0, {half:g}) m (inside the "
                             f"{self.patch}), got {self.cop_margin_m}")


def _skew(r: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def tangent_basis(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents ``(t1, t2)`` with ``(t1, t2, n)`` right-handed."""
    n = np.asarray(normal, dtype=float)
    ref = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = ref - (ref @ n) * n
    t1 /= np.linalg.norm(t1)
    return t1, _skew(n) @ t1


@lru_cache(maxsize=64)
def _edges_cached(normal: tuple[float, float, float], mu: float) -> np.ndarray:
    n = np.asarray(normal, dtype=float)
    t1, t2 = tangent_basis(n)
    edges = np.stack([n + mu * t1, n - mu * t1, n + mu * t2, n - mu * t2], axis=1)
    edges = edges / np.linalg.norm(edges, axis=0)
    edges.flags.writeable = False
    return edges


def pyramid_edges(normal: npt.ArrayLike, mu: float) -> np.ndarray:
    """(3, 4) unit edge directions of the inscribed friction pyramid (read-only)."""
    if type(normal) is tuple and type(mu) is float:   # fast path: a SupportSurface's fields
        try:
            return _edges_cached(normal, mu)
        except TypeError:   # unhashable entries
            pass
    return _edges_cached(tuple(float(x) for x in np.asarray(normal).reshape(3)), float(mu))


@lru_cache(maxsize=16)
def _corners_cached(margin_m: float, patch: str = "sole") -> np.ndarray:
    c2 = inset_rectangle(PATCH_RECTANGLES[patch], margin_m)
    c = np.hstack([c2, np.zeros((N_CORNERS, 1))])
    c.flags.writeable = False
    return c


def sole_corners_local(margin_m: float = 0.0, patch: str = "sole") -> np.ndarray:
    """(4, 3) sole (or palm) corners (m) in its frame, moved ``margin_m`` inwards (read-only).

    z = 0 on the contact plane.
    """
    return _corners_cached(float(margin_m), patch)


def contact_wrench_matrix(rotation_world: np.ndarray, surface: SupportSurface,
                          corners_local: np.ndarray | None = None,
                          out: np.ndarray | None = None) -> np.ndarray:
    """(6, 16) map from the ray intensities ``lambda`` (N) to the contact wrench.

    The wrench is (force, torque about the sole origin), world axes. Column ``4 i + j`` is
    edge ``j`` at corner ``i``. ``out``: optional C-contiguous (6, 16) array to write into.
    """
    edges = pyramid_edges(surface.normal_world, surface.mu)
    K = (_corner_skews(surface.cop_margin_m, surface.patch) if corners_local is None
         else _skews(np.asarray(corners_local)))
    if out is None:
        G = np.empty((6, N_RAYS))
    elif out.shape != (6, N_RAYS) or not out.flags.c_contiguous:
        raise ValueError("out must be a C-contiguous (6, 16) array")
    else:
        G = out
    # forces: the edges, repeated for every corner (column 4 i + j = edge j)
    G[0:3].reshape(3, N_CORNERS, N_EDGES)[:] = edges[:, None, :]
    # torques: (R c_i) x e_j = R (c_i x (R^T e_j)), all corners in one product
    t_local = (K @ (rotation_world.T @ edges)).reshape(N_CORNERS, 3, N_EDGES)
    np.matmul(rotation_world, t_local.transpose(1, 0, 2).reshape(3, N_RAYS), out=G[3:6])
    return G


def _skews(corners: np.ndarray) -> np.ndarray:
    """(3 k, 3) stacked skew matrices of k corner positions."""
    return np.vstack([_skew(c) for c in corners])


@lru_cache(maxsize=16)
def _corner_skews(margin_m: float = 0.0, patch: str = "sole") -> np.ndarray:
    return _skews(sole_corners_local(margin_m, patch))


def corner_forces(G_lambda: np.ndarray, surface: SupportSurface) -> np.ndarray:
    """(4, 3) corner forces (N, world) from the 16 ray intensities of one contact."""
    edges = pyramid_edges(np.asarray(surface.normal_world, dtype=float), surface.mu)
    lam = np.asarray(G_lambda).reshape(N_CORNERS, N_EDGES)
    return lam @ edges.T
