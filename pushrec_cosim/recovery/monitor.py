"""The run monitor: fall and full-stop detection, the run summary (DESIGN.md ``run`` fields).

Definitions (issue contract): a fall is the pelvis below 0.6 m or a body other than the
soles touching the environment, a hand or forearm on a wall or rail excepted (the plant
reports it); a full stop is a COM speed below
:data:`STOP_SPEED_M_S` held for :data:`STOP_HOLD_S`, counted from the end of the push and,
when a step was commanded, from its touch-down. The time to stop is the start of the held
window minus t_I.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from pushrec_cosim.config.outcomes import outcome_of

if TYPE_CHECKING:
    from pushrec_cosim.config.run import ResolvedRun

STOP_SPEED_M_S = 0.05
STOP_HOLD_S = 0.5


class RunMonitor:
    """Watches a run step by step and fills its summary (the module docstring's definitions).

    Args:
        run: the run (push onset and duration, simulated duration, reflex time).
    """

    def __init__(self, run: ResolvedRun) -> None:
        push = run.scenario.push
        self.t_i, self.t_b = push.onset, push.onset + push.duration
        self.duration_s = run.scenario.duration
        self._since: float | None = None
        self.summary: dict = {
            "recovered": False, "outcome": None, "fall_reason": None, "support_change": False,
            "limb": None,
            "P": None, "touchdown_position": None, "com_after_push": None,
            "com_vel_after_push": None, "t_BR": push.onset + run.method.reflex_time,
            "t_E": None, "final_com": None, "time_to_stop_s": None, "offline_time_s": 0.0}

    @property
    def stopped(self) -> bool:
        """True once a full stop has been seen (``time_to_stop_s`` is set)."""
        return self.summary["time_to_stop_s"] is not None

    def observe(self, t: float, com: np.ndarray, com_vel: np.ndarray, planner) -> None:
        """Record the state at t (plant outputs and the planner's state after its step)."""
        s = self.summary
        if s["com_after_push"] is None and t >= self.t_b - 1e-9:
            s["com_after_push"] = [float(x) for x in com]
            s["com_vel_after_push"] = [float(x) for x in com_vel]
        if planner.command is not None and not s["support_change"]:
            c = planner.command
            s.update(support_change=True, limb=c.limb, P=list(c.target_position_world),
                     t_E=c.lift_off_s + c.step_time_s)
        if planner.touchdown_position is not None:
            s["touchdown_position"] = [float(x) for x in planner.touchdown_position]
        s["offline_time_s"] = planner.offline_time_s
        armed = t >= self.t_b - 1e-9 and (planner.swing_limb is None or planner.landed)
        speed = float(np.linalg.norm(com_vel))
        if not armed or speed >= STOP_SPEED_M_S:
            self._since = None
        elif self._since is None:
            self._since = t
        if self._since is not None and not self.stopped \
                and t - self._since >= STOP_HOLD_S - 1e-9:
            s["time_to_stop_s"] = self._since - self.t_i

    def end(self, reason: str | None) -> None:
        """Mark the run as ended at the current step with ``reason`` (None: not ended)."""
        if reason is not None and self.summary["fall_reason"] is None:
            self.summary["fall_reason"] = reason

    def finish(self, t: float, com: np.ndarray, com_vel: np.ndarray, wall_s: float) -> dict:
        """Complete and return the summary from the last state.

        ``t`` in s, ``com`` (m) and ``com_vel`` (m/s) world, ``wall_s`` the run's wall time
        (s). Recovered means no end reason and a full stop; a run that has neither gets the
        reason "no full stop within ...". ``outcome`` is the class of the end reason
        (:mod:`pushrec_cosim.config.outcomes`).
        """
        s = self.summary
        s["final_com"] = [float(x) for x in com]
        s["recovered"] = s["fall_reason"] is None and self.stopped
        if s["fall_reason"] is None and not s["recovered"]:
            s["fall_reason"] = (f"no full stop within {self.duration_s} s "
                                f"(COM speed {np.linalg.norm(com_vel):.3f} m/s)")
        s["outcome"] = outcome_of(s["recovered"], s["fall_reason"])
        s["wall_time_s"] = wall_s
        s["real_time_factor"] = t / wall_s if wall_s > 0 else None
        return s
