"""The exception family of pushrec-cosim.

Every error carries the data a user needs to fix the input, and its message says how.
The CLI turns any :class:`PushRecError` raised by bad input into a one-line message on
stderr and exit code 2.
"""

from __future__ import annotations


class PushRecError(Exception):
    """Root of all pushrec-cosim errors."""


class StudySpecError(PushRecError, ValueError):
    """A study, environment or parameter file (or value) is invalid.

    Attributes:
        file: the file that holds the bad value (or ``None`` for a value given in code).
        key: the dotted key of the bad value (``surface[1].normal``).
        fix: what is allowed / how to correct it.
    """

    def __init__(self, message: str, *, file: str | None = None, key: str | None = None,
                 fix: str | None = None) -> None:
        self.file = file
        self.key = key
        self.fix = fix
        where = ": ".join(x for x in (file, key) if x)
        text = f"{where}: {message}" if where else message
        if fix:
            text += f" ({fix})"
        super().__init__(text)


class ModelError(PushRecError):
    """The virtual human model is inconsistent (e.g. engines disagree, unknown joint)."""


class PlannerInfeasible(PushRecError):
    """The simple-model planner found no stabilising support change.

    Attributes:
        reason: a short machine-readable reason (``"no_feasible_P"``, ``"unreachable"``...).
        n_regions: candidate regions tried by the support change, if it got that far.
    """

    def __init__(self, message: str, *, reason: str = "infeasible",
                 n_regions: int | None = None) -> None:
        self.reason = reason
        self.n_regions = n_regions
        super().__init__(message)


class StaticRegionUnbounded(PushRecError):
    """The static stability region of a set of contacts is unbounded (or beyond the box).

    Attributes:
        reason: ``"unbounded"`` or ``"beyond_box"`` (bounded but larger than the LPs' box).
        vertices_clipped: (N, 2) the region clipped by the box, m (for a drawing only).
    """

    def __init__(self, message: str, *, reason: str = "unbounded",
                 vertices_clipped=None) -> None:
        self.reason = reason
        self.vertices_clipped = vertices_clipped
        super().__init__(message)


class ControllerQPFailed(PushRecError):
    """The whole-body QP failed or was infeasible at time ``time_s``."""

    def __init__(self, message: str, *, time_s: float | None = None,
                 reason: str = "qp_failed") -> None:
        self.time_s = time_s
        self.reason = reason
        super().__init__(message if time_s is None else f"t={time_s:.3f} s: {message}")


class ControllerInputError(PushRecError, ValueError):
    """The controller was given a state or a contact set it cannot use."""


class PlantDiverged(PushRecError):
    """The physics plant produced non-finite or exploding states."""


class FMUCallError(PushRecError):
    """An FMU function did not return OK."""

    def __init__(self, fmu: str, function: str, status: object, time_s: float,
                 log: list[str] | None = None) -> None:
        self.fmu, self.function, self.status, self.time_s = fmu, function, status, time_s
        self.log = list(log or [])
        super().__init__(f"{fmu}: {function} returned {status} at t={time_s:.4f} s")


class MissingExtra(PushRecError, ImportError):
    """An optional feature's packages are not installed.

    The message names the extra that installs them (``pip install 'pushrec-cosim[EXTRA]'``).

    Attributes:
        extra: the name of the optional-dependency group (``pdf``, ``dask``, ``dev``).
    """

    def __init__(self, feature: str, *, extra: str) -> None:
        self.extra = extra
        super().__init__(f"{feature}: pip install 'pushrec-cosim[{extra}]'")


def require_extra(module: str, feature: str, extra: str):
    """Import and return ``module``, or raise :class:`MissingExtra`.

    ``feature`` says what needs it (e.g. ``"PDF reports need WeasyPrint"``); the error is
    raised when the module or one of its own dependencies is not installed.
    """
    import importlib

    try:
        return importlib.import_module(module)
    except ModuleNotFoundError:
        raise MissingExtra(feature, extra=extra) from None
