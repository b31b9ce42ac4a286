"""Push recovery of the whole-body VH: planner + controller in closed loop on the plant."""

__all__ = ["RecoveryResult", "run_recovery"]


def __getattr__(name: str):
    # Lazy: the FMUs import recovery.roles and must not import the loop's pandas log.
    if name in __all__:
        from pushrec_cosim.recovery import loop

        return getattr(loop, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
