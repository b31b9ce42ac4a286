"""FMI co-simulation: the three units as FMUs, their SSP system, and the FMPy master.

Only this package and ``fmus/`` import fmpy / pythonfmu. ``run_fmu(resolved)`` runs a
:class:`~pushrec_cosim.config.run.ResolvedRun` through the FMUs and returns the same
:class:`~pushrec_cosim.recovery.RecoveryResult` as the in-process loop.
"""

from __future__ import annotations


def run_fmu(resolved, **kwargs):
    """See :func:`pushrec_cosim.cosim.master.run_fmu`."""
    from pushrec_cosim.cosim.master import run_fmu as _run

    return _run(resolved, **kwargs)


__all__ = ["run_fmu"]
