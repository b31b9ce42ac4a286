"""The outcome of a run: one word per class, from the reason that ended it.

A run that ends normally is one of:

* ``recovered``: no end reason and a full stop (:mod:`pushrec_cosim.recovery.monitor`);
* ``fell``: the plant reported a fall (pelvis low, a body other than the soles touching
  the environment, self-collision);
* ``not_stopped``: neither a fall nor a full stop within the simulated duration;
* ``diverged``: the plant's state went non-finite or beyond physical speeds (a numerical
  accident of the simulation, never counted as a fall);
* ``infeasible``: the planner found no support change that recovers;
* ``controller_failed``: the controller's QP had no solution.

A run whose function raised or whose worker died is recorded with status ``failed`` and
counts as outcome ``failed``. The class is read from the end reason's first words, which
the three masters (and the FMUs' logs) share; an unknown reason is ``failed``.
"""

from __future__ import annotations

OUTCOMES = ("recovered", "fell", "not_stopped", "diverged", "infeasible",
            "controller_failed")
#: The outcome of a record whose status is ``failed`` (an exception, a crashed worker).
FAILED = "failed"
#: Every outcome a summary can count, in display order.
ALL_OUTCOMES = (*OUTCOMES, FAILED)

#: The first words of each end reason (the in-process loop's words) and its outcome.
REASON_PREFIXES = (
    ("fall at", "fell"),
    ("no full stop within", "not_stopped"),
    ("plant diverged:", "diverged"),
    ("planner infeasible", "infeasible"),
    ("controller QP failed:", "controller_failed"),
)


def outcome_of(recovered: bool, reason: str | None) -> str:
    """The outcome of a finished run from ``recovered`` and its end reason."""
    if recovered:
        return "recovered"
    for prefix, outcome in REASON_PREFIXES:
        if reason is not None and reason.startswith(prefix):
            return outcome
    return FAILED
