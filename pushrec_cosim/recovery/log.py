"""The time series of a run: one row per control period, numeric columns only.

Columns (units in the names' suffixes where not obvious):
``t`` (s); ``q_0..q_45`` (Pinocchio order); ``v_0..v_44``; ``com_x, com_y, com_z`` (m,
world); ``com_vx, com_vy, com_vz`` (m/s); ``e_kcom, e_kint`` (J); per limb
``<limb>_f{x,y,z}`` (N) and ``<limb>_t{x,y,z}`` (N m about the sole origin, world axes),
``<limb>_contact`` (0/1); ``tau_0..tau_38`` (N m, the torques held over the next period);
``qp_flags`` (what the controller's QP gave up, :data:`~.roles.QP_FLAGS` bits).
No wall-clock column: two runs of the same parameters give identical frames.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from pushrec_cosim.plant.base import PlantObservation


class RunLog:
    """Accumulates rows; :meth:`frame` builds the DataFrame once at the end."""

    def __init__(self, limbs: tuple[str, ...]) -> None:
        self.limbs = limbs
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
        cols = ["t", *(f"q_{i}" for i in range(nq)), *(f"v_{i}" for i in range(nv)),
                "com_x", "com_y", "com_z", "com_vx", "com_vy", "com_vz", "e_kcom", "e_kint"]
        for limb in self.limbs:
            cols += [f"{limb}_{c}" for c in ("fx", "fy", "fz", "tx", "ty", "tz")]
            cols.append(f"{limb}_contact")
        return [*cols, *(f"tau_{i}" for i in range(ntau)), "qp_flags"]

    def frame(self) -> pd.DataFrame:
        """The rows as one DataFrame (columns: module docstring; empty without rows)."""
        if not self._rows:
            return pd.DataFrame()
        return pd.DataFrame(np.vstack(self._rows), columns=self._columns)
