"""The Plant interface: what a controller loop (or the Plant FMU) needs from a simulator.

A plant is torque controlled and zero-order holds the joint torques over a control period
made of a whole number of internal steps. All vectors follow Pinocchio's conventions so
the numerics never see the simulator's own ordering:

* ``q`` (nq = 46): pelvis-frame position (world, m), orientation quaternion (x, y, z, w),
  then the 39 joint angles (rad) in :attr:`VirtualHuman.joint_names` order;
* ``v`` (nv = 45): pelvis linear velocity (m/s) and angular velocity (rad/s), both in the
  pelvis frame (Pinocchio's LOCAL free-flyer convention), then joint rates (rad/s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from pushrec_cosim.errors import StudySpecError


@dataclass(frozen=True)
class PushSpec:
    """A constant force on a link, world frame, applied on [onset_s, onset_s + duration_s).

    The force acts at the link's centre of mass, so it produces no moment about it.
    """

    link: str = "pelvis"
    force_world_N: tuple[float, float, float] = (0.0, 0.0, 0.0)
    onset_s: float = 0.0
    duration_s: float = 0.0

    def active(self, time_s: float) -> bool:
        """True if the push acts at ``time_s`` (s), in [onset_s, onset_s + duration_s)."""
        # Half-open window; a tiny guard so float time stamps like 0.1 - 1e-17 count once.
        return self.onset_s - 1e-9 <= time_s < self.onset_s + self.duration_s - 1e-9

    @property
    def impulse_Ns(self) -> np.ndarray:
        """Force times duration, (3,) N s, world."""
        return np.asarray(self.force_world_N) * self.duration_s


@dataclass(frozen=True)
class PlantObservation:
    """One reading of the plant at ``time_s`` (see the module docstring for q and v)."""

    time_s: float
    q: np.ndarray
    v: np.ndarray
    com_world: np.ndarray
    com_velocity_world: np.ndarray
    sole_in_contact: dict[str, bool]
    sole_wrench_world: dict[str, np.ndarray]  # (6,): force (N), torque about the sole origin (N m)
    sole_cop_world: dict[str, np.ndarray | None]  # centre of pressure, m (None: no contact)
    touching_links: tuple[str, ...]  # links touching the environment
    fallen: bool
    fall_reason: str | None = None
    extras: dict = field(default_factory=dict)

    @property
    def base_position_world(self) -> np.ndarray:
        """Pelvis-frame origin, (3,) m, world (``q[:3]``)."""
        return self.q[:3]

    @property
    def base_quaternion_xyzw(self) -> np.ndarray:
        """Pelvis orientation, world, quaternion (x, y, z, w) (``q[3:7]``)."""
        return self.q[3:7]


class Plant(Protocol):
    """reset / step / observe / close: the whole surface a loop or an FMU needs."""

    time_step_s: float

    def reset(self, q: np.ndarray | None = None, v: np.ndarray | None = None) -> None:
        """Put the plant at (q, v) (module conventions) and its clock at 0.

        ``q`` None: the plant's default configuration (see each plant); ``v`` None: at rest.
        """
        ...

    def set_push(self, push: PushSpec) -> None:
        """Apply ``push`` from now on (it replaces the previous one)."""
        ...

    def step(self, tau: np.ndarray, n_steps: int = 1) -> None:
        """Integrate ``n_steps`` internal steps holding the joint torques ``tau`` (N m)."""
        ...

    def observe(self) -> PlantObservation:
        """The plant's state at its current time."""
        ...

    def close(self) -> None:
        """Release the simulator (a closed plant is not used again)."""
        ...


def steps_per_period(period_s: float, time_step_s: float, *, key: str = "controller_period",
                     file: str | None = None) -> int:
    """Internal steps in one control period; the period must be a whole multiple."""
    if not (math.isfinite(period_s) and period_s > 0):
        raise StudySpecError(f"must be a positive number of seconds, got {period_s!r}",
                             key=key, file=file)
    n = round(period_s / time_step_s)
    if n < 1 or abs(n * time_step_s - period_s) > 1e-9 * max(1.0, period_s):
        raise StudySpecError(
            f"{period_s:g} s is not a whole multiple of the plant step {time_step_s:g} s",
            key=key, file=file,
            fix=f"use a multiple of {time_step_s:g} s, e.g. {max(n, 1) * time_step_s:g} s")
    return n
