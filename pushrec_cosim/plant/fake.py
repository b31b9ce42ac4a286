"""A scripted, kinematic plant behind the :class:`~pushrec_cosim.plant.base.Plant` interface.

For fast tests of the step protocol, the monitor and the masters: no physics. The
configuration is held at ``q`` (velocity zero); the COM starts at ``com_world`` with the
velocity ``com_velocity_world``, which decays as exp(-t / ``decay_time_s``) (None: held),
and moves by its integral; every sole is in contact and carries an equal share of the
weight (world z); the torques are recorded, not applied. At ``fall_at_s`` the plant
reports a fall (``fall_reason``), from ``diverge_at_s`` on :meth:`observe` raises
:class:`~pushrec_cosim.errors.PlantDiverged`. Time advances by whole steps.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from pushrec_cosim.config.constants import GRAVITY_MPS2, VH_MASS_KG
from pushrec_cosim.config.settings import FEET, LIMBS
from pushrec_cosim.errors import PlantDiverged, StudySpecError
from pushrec_cosim.plant.base import PlantObservation, PushSpec

SOLES = FEET


class FakePlant:
    """See the module docstring; lengths in m, times in s, mass in kg."""

    def __init__(self, q: npt.ArrayLike, *, time_step_s: float = 1e-3,
                 com_world: npt.ArrayLike = (0.0, 0.0, 0.9),
                 com_velocity_world: npt.ArrayLike = (0.0, 0.0, 0.0),
                 decay_time_s: float | None = None, fall_at_s: float | None = None,
                 fall_reason: str = "scripted fall", diverge_at_s: float | None = None,
                 mass_kg: float = VH_MASS_KG, soles: tuple[str, ...] = SOLES) -> None:
        if not time_step_s > 0:
            raise StudySpecError(f"must be > 0 s, got {time_step_s!r}", key="plant.time_step")
        self.time_step_s = float(time_step_s)
        self.com0 = np.asarray(com_world, dtype=float)
        self.vel0 = np.asarray(com_velocity_world, dtype=float)
        self.decay_time_s, self.fall_at_s, self.fall_reason = decay_time_s, fall_at_s, fall_reason
        self.diverge_at_s, self.mass_kg, self.soles = diverge_at_s, mass_kg, soles
        self.push = PushSpec()
        self.taus: list[np.ndarray] = []  # the torques of every step() call, N m
        self.reset(q)

    def reset(self, q: npt.ArrayLike | None = None, v: npt.ArrayLike | None = None) -> None:
        """Hold the configuration ``q`` (None: keep the current one), velocity ``v``.

        ``v`` None: zero. Time restarts at 0; the COM script restarts with it.
        """
        if q is not None:
            self.q = np.asarray(q, dtype=float).copy()
        self.v = np.zeros(len(self.q) - 1) if v is None else np.asarray(v, dtype=float)
        self.steps = 0

    def set_push(self, push: PushSpec) -> None:
        """Record ``push`` (:attr:`push`); it does not move the scripted COM."""
        self.push = push  # recorded only: the COM follows its script

    def step(self, tau: np.ndarray, n_steps: int = 1) -> None:
        """Advance ``n_steps`` steps; ``tau`` (N m) is recorded in :attr:`taus`, not applied."""
        self.taus.append(np.asarray(tau, dtype=float).copy())
        self.steps += n_steps

    @property
    def time_s(self) -> float:
        """The plant's clock, s: steps done times the step."""
        return self.steps * self.time_step_s

    def _com(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        if self.decay_time_s is None:
            return self.com0 + self.vel0 * t, self.vel0.copy()
        tau, e = self.decay_time_s, math.exp(-t / self.decay_time_s)
        return self.com0 + self.vel0 * tau * (1.0 - e), self.vel0 * e

    def observe(self) -> PlantObservation:
        """The scripted state at :attr:`time_s`; PlantDiverged from ``diverge_at_s`` on."""
        t = self.time_s
        if self.diverge_at_s is not None and t >= self.diverge_at_s - 1e-9:
            raise PlantDiverged(f"plant state diverged at t={t:.3f} s (scripted)")
        com, vel = self._com(t)
        fz = self.mass_kg * GRAVITY_MPS2 / len(self.soles)
        fallen = self.fall_at_s is not None and t >= self.fall_at_s - 1e-9
        limbs = (*self.soles, *(s for s in LIMBS if s not in self.soles))  # hands: no contact
        return PlantObservation(
            time_s=t, q=self.q.copy(), v=self.v.copy(), com_world=com, com_velocity_world=vel,
            sole_in_contact={s: s in self.soles for s in limbs},
            sole_wrench_world={s: np.array([0.0, 0.0, fz if s in self.soles else 0.0, 0.0,
                                            0.0, 0.0]) for s in limbs},
            sole_cop_world=dict.fromkeys(limbs), touching_links=(), fallen=fallen,
            fall_reason=self.fall_reason if fallen else None)

    def close(self) -> None:
        """Nothing to release."""

    def __enter__(self) -> FakePlant:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
