"""The time series of a run: one row per control period, numeric columns only.

Columns named by quantity, joint and unit (:mod:`.columns`): ``t [s]``; ``q.base.x [m]``
.. ``q.<joint> [rad]`` (Pinocchio's q); ``v.base.vx [m/s]`` .. ``v.<joint> [rad/s]``
(Pinocchio's v); ``com.x [m]``, ``com_vel.x [m/s]``; ``e_kcom [J]``, ``e_kint [J]``; per
limb ``force.<limb>.x [N]``, ``moment.<limb>.x [N.m]`` (about the sole origin, world
axes), ``contact.<limb> [-]``; ``tau.<joint> [N.m]`` (the torques held over the next
period); ``qp_flags [-]`` (what the controller's QP gave up, :data:`~.roles.QP_FLAGS`).
No wall-clock column: two runs of the same parameters give identical frames.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from pushrec_cosim.plant.base import PlantObservation
from pushrec_cosim.recovery import columns


class RunLog:
    """Accumulates rows; :meth:`frame` builds the DataFrame once at the end."""

    def __init__(self, limbs: tuple[str, ...], joint_names: tuple[str, ...] | None = None
                 ) -> None:
        """``joint_names``: the VH's (default: :func:`~pushrec_cosim.model.vh.build_vh`'s)."""
        if joint_names is None:
            from pushrec_cosim.model.vh import build_vh

            joint_names = build_vh().joint_names
        self.limbs = limbs
        self.joint_names = tuple(joint_names)
        self._rows: list[np.ndarray] = []
        self._columns: list[str] | None = None

    def append(self, obs: PlantObservation, e_kcom: float, e_kint: float,
               tau: np.ndarray, qp_flags: int = 0) -> None:
        """Add the row of ``obs.time_s``.

        ``e_kcom``, ``e_kint``: the controller's kinetic energies (J); ``tau``: the torques
        (N m) it holds over the next period; ``qp_flags``: what its QP gave up.
        """
        parts = [np.array([obs.time_s]), obs.q, obs.v, obs.com_world, obs.com_velocity_world,
                 np.array([e_kcom, e_kint])]
        for limb in self.limbs:
            parts.append(obs.sole_wrench_world[limb])
            parts.append(np.array([float(obs.sole_in_contact[limb])]))
        parts += [tau, np.array([float(qp_flags)])]
        if self._columns is None:
            self._columns = self._names(len(obs.q), len(obs.v), len(tau))
        self._rows.append(np.concatenate(parts))

    def _names(self, nq: int, nv: int, ntau: int) -> list[str]:
        n = len(self.joint_names)
        if (nq, nv, ntau) != (7 + n, 6 + n, n):
            raise ValueError(f"a row of nq={nq}, nv={nv}, {ntau} torques does not fit the "
                             f"{n} joints of the VH")
        return columns.run_columns(self.joint_names, self.limbs, ntau)

    def frame(self) -> pd.DataFrame:
        """The rows as one DataFrame (columns: module docstring; empty without rows)."""
        if not self._rows:
            return pd.DataFrame()
        return pd.DataFrame(np.vstack(self._rows), columns=self._columns)
