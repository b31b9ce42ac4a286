"""Push recovery of the whole-body VH: planner + controller in closed loop on the plant."""

from pushrec_cosim.recovery.loop import RecoveryResult, run_recovery

__all__ = ["RecoveryResult", "run_recovery"]
