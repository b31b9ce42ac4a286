"""Rigid-body terms of the virtual human from Pinocchio, and the kinetic-energy split.

Conventions (Pinocchio, kept everywhere in :mod:`pushrec_cosim.wbc`):

* ``q`` (nq,): free-flyer position (m, world), quaternion ``xyzw`` of the base, joints (rad);
* ``v`` (nv,): free-flyer velocity **linear then angular**, both in the LOCAL base frame
  (m/s, rad/s), then joint rates (rad/s). The paper's ``T`` orders the root twist angular
  then linear, so its rows ``M~(4:6, :)`` (linear) are rows ``M[0:3, :]`` here.

Kinetic energy split (paper eqs. (2)-(4), (7)-(11)): with LOCAL free-flyer velocity, the
rows ``M[0:3, :] v`` are the total linear momentum expressed in the base frame,
``R_base^T m v_com``; its norm is the norm of ``m v_com``, so

    E_KCOM = 1/2 v^T M_v v,   M_v = (1/m) M[0:3, :]^T M[0:3, :]   (= 1/2 m |v_com|^2)
    E_KINT = 1/2 v^T M_w v,   M_w = M - M_v                       (>= 0, Koenig)

Contact frames: Jacobians and drifts are in ``LOCAL_WORLD_ALIGNED`` (origin of the frame,
axes of the world): ``J (6, nv)`` maps ``v`` to (linear velocity of the frame origin,
angular velocity), both in world axes; ``drift = Jdot v`` (6,) is the classical
acceleration at zero ``vdot``. The generalised force of a wrench ``w = (f, tau)`` (N, N m;
torque about the frame origin, world axes) is ``J^T w``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pushrec_cosim.errors import ModelError

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class FrameState:
    """Kinematics of one frame (a sole), world axes.

    Attributes:
        position_world: origin, m.
        rotation_world: (3, 3) rotation frame -> world.
        twist_world: (6,) linear velocity of the origin (m/s), angular velocity (rad/s).
        jacobian: (6, nv) ``LOCAL_WORLD_ALIGNED`` Jacobian.
        drift: (6,) ``Jdot v``: classical linear acceleration (m/s^2) and angular
            acceleration (rad/s^2) at zero generalised acceleration.
    """

    position_world: np.ndarray
    rotation_world: np.ndarray
    twist_world: np.ndarray
    jacobian: np.ndarray
    drift: np.ndarray


@dataclass(frozen=True)
class DynamicsTerms:
    """Everything the QP needs at one state ``(q, v)``.

    Attributes:
        M: (nv, nv) joint-space inertia matrix (paper's M~), kg, kg m, kg m^2.
        h: (nv,) nonlinear effects ``C(q, v) v + g(q)`` (paper's ``N T - M~ G``), N, N m.
        mass_kg: total mass, kg.
        com_world: (3,) centre of mass, m.
        com_velocity_world: (3,) m/s.
        centroidal_momentum: (6,) linear (kg m/s) then angular (kg m^2/s) momentum about
            the COM, world axes (``Ag v``).
        M_v, M_w: (nv, nv) COM and internal kinetic-energy matrices (eqs. (3), (4)).
        frames: sole frame name -> :class:`FrameState`.
    """

    M: np.ndarray
    h: np.ndarray
    mass_kg: float
    com_world: np.ndarray
    com_velocity_world: np.ndarray
    centroidal_momentum: np.ndarray
    M_v: np.ndarray
    M_w: np.ndarray
    frames: dict[str, FrameState]


def energy_matrices(M: np.ndarray, mass_kg: float) -> tuple[np.ndarray, np.ndarray]:
    """``(M_v, M_w)`` of eqs. (3)-(4) from the inertia matrix (Pinocchio ordering)."""
    lin = M[0:3, :]
    M_v = lin.T @ (lin * (1.0 / mass_kg))
    return M_v, M - M_v


def kinetic_energies(terms: DynamicsTerms, v: np.ndarray, total: bool = True
                     ) -> tuple[float, float, float]:
    """``(E_K, E_KCOM, E_KINT)`` at velocity ``v``, J (``total`` False: E_K not computed, nan)."""
    e_k = 0.5 * float(v @ terms.M @ v) if total else float("nan")
    e_com = 0.5 * float(v @ terms.M_v @ v)
    return e_k, e_com, 0.5 * float(v @ terms.M_w @ v)


def check_state(model: pin.Model, q: np.ndarray, v: np.ndarray, *,
                free_flyer: bool | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Validate shapes and finiteness of ``(q, v)``; return them as float arrays.

    ``free_flyer``: whether the root joint is a free flyer (its quaternion is checked);
    looked up in the model when ``None``.

    Raises:
        ValueError: wrong size, NaN/inf, or a base quaternion far from unit norm.
    """
    q = np.asarray(q, dtype=float).reshape(-1)
    v = np.asarray(v, dtype=float).reshape(-1)
    if q.shape != (model.nq,):
        raise ValueError(f"q has {q.size} entries, the model needs nq={model.nq} "
                         "(xyz, quaternion xyzw, joints in Pinocchio order)")
    if v.shape != (model.nv,):
        raise ValueError(f"v has {v.size} entries, the model needs nv={model.nv} "
                         "(LOCAL linear, LOCAL angular, joint rates)")
    if not (math.isfinite(q.sum()) and math.isfinite(v.sum())):   # cheap test first
        for name, x in (("q", q), ("v", v)):
            if not np.all(np.isfinite(x)):
                bad = np.flatnonzero(~np.isfinite(x)).tolist()
                raise ValueError(f"{name} has non-finite entries at indices {bad}; "
                                 "the plant state is corrupt (check the plant for divergence)")
        # a finite q and v whose sum overflows: fall through
    if free_flyer is None:
        free_flyer = model.joints[1].shortname() == "JointModelFreeFlyer"
    if free_flyer:
        qb = q[3:7]
        nrm = math.sqrt(qb @ qb)
        if abs(nrm - 1.0) > 1e-3:
            raise ValueError(f"base quaternion q[3:7] has norm {nrm:.6g}, expected 1 "
                             "(normalise it)")
    return q, v


class DynamicsComputer:
    """Computes :class:`DynamicsTerms` for a fixed model and set of sole frames.

    Args:
        model: Pinocchio model with a free-flyer root.
        frame_names: names of the contact/swing frames (the soles).
    """

    def __init__(self, model: pin.Model, frame_names: Sequence[str]) -> None:
        self.model = model
        self.data = model.createData()
        self.frame_ids: dict[str, int] = {}
        for name in frame_names:
            if not model.existFrame(name):
                raise ModelError(f"frame {name!r} is not in the Pinocchio model "
                                 f"{model.name!r}; use one of its sole frames")
            self.frame_ids[name] = model.getFrameId(name)
        self.mass_kg = float(pin.computeTotalMass(model))
        self._free_flyer = model.joints[1].shortname() == "JointModelFreeFlyer"
        self._zero_v = np.zeros(model.nv)
        self._lower = np.tril(np.ones((model.nv, model.nv), dtype=bool), -1)

    def compute(self, q: np.ndarray, v: np.ndarray,
                frames: Sequence[str] | None = None) -> DynamicsTerms:
        """All terms at ``(q, v)`` (validated by :func:`check_state`).

        ``frames``: the frames whose :class:`FrameState` is computed (default: all of
        this computer's); the others are left out of :attr:`DynamicsTerms.frames`.
        """
        model, data = self.model, self.data
        q, v = check_state(model, q, v, free_flyer=self._free_flyer)
        ids = self.frame_ids if frames is None else {n: self.frame_ids[n] for n in frames}
        # Kinematics with zero acceleration: frame accelerations are then the drifts.
        pin.forwardKinematics(model, data, q, v, self._zero_v)
        pin.computeJointJacobians(model, data)      # at the placements just computed
        pin.updateFramePlacements(model, data)
        states: dict[str, FrameState] = {}
        oMfs = data.oMf
        for name, fid in ids.items():
            oMf = oMfs[fid]
            states[name] = FrameState(
                position_world=oMf.translation.copy(), rotation_world=oMf.rotation.copy(),
                twist_world=pin.getFrameVelocity(model, data, fid, _LWA).vector,
                jacobian=pin.getFrameJacobian(model, data, fid, _LWA),
                drift=pin.getFrameClassicalAcceleration(model, data, fid, _LWA).vector)
        M = pin.crba(model, data, q)                 # upper triangle
        M = M.copy()
        np.copyto(M, M.T, where=self._lower)         # symmetric
        h = pin.nonLinearEffects(model, data, q, v).copy()
        h += model.damping * v  # the joints' passive damping (the URDF's; the plant's too)
        pin.ccrba(model, data, q, v)                 # centroidal map, momentum and COM
        hg = data.hg.vector.copy()
        M_v, M_w = energy_matrices(M, self.mass_kg)
        return DynamicsTerms(M=M, h=h, mass_kg=self.mass_kg, com_world=data.com[0].copy(),
                             com_velocity_world=hg[:3] / self.mass_kg, centroidal_momentum=hg,
                             M_v=M_v, M_w=M_w, frames=states)


def frame_names_of(sole_frames: Mapping[str, str]) -> list[str]:
    """Frame names in a stable (sorted by limb) order."""
    return [sole_frames[k] for k in sorted(sole_frames)]
