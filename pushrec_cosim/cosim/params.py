"""FMU parameters: the run JSON plus individual parameters that override its fields.

Every FMU has a ``run_json`` String parameter (a :class:`ResolvedRun`, environment
embedded) and the scalar parameters of :mod:`.interface` (push force, onset, weights...).
An individual parameter reads as the run's value until it is set; once set (fmi2Set...
before fmi2ExitInitializationMode) it overrides that field, and the run is resolved again
with the study layer's rules, so derived fields (push magnitude, planner step, effective
post-step time, plant steps per period) follow. Setting ``environment`` replaces the
embedded environment by the shipped one of that name. Setting a parameter to the value it
already has changes nothing.
"""

from __future__ import annotations

from typing import Any

from pushrec_cosim.config.run import ResolvedRun
from pushrec_cosim.errors import StudySpecError

_FILE = "<FMU parameters>"


def get_key(run_dict: dict[str, Any], dotted: str) -> Any:
    """The value at the dotted key (``scenario.push.onset``) of a nested mapping."""
    x: Any = run_dict
    for part in dotted.split("."):
        x = x[part]
    return x


class _Environments:
    """The embedded environment for its own name, else the shipped ones."""

    def __init__(self, run: ResolvedRun) -> None:
        from pushrec_cosim.study.resolve import EnvironmentCache

        self.name, self.spec = run.scenario.environment, run.scenario.environment_spec
        self.shipped = EnvironmentCache(None)

    def get(self, name_or_path: str, file: str | None) -> tuple[str, dict[str, Any]]:
        if name_or_path == self.name:
            return self.name, self.spec
        return self.shipped.get(name_or_path, file)


def with_overrides(run: ResolvedRun, overrides: dict[str, Any]) -> ResolvedRun:
    """``run`` with ``{dotted key: value}`` applied and resolved again (see module doc)."""
    d = run.to_dict()
    if all(_same(get_key(d, k), v) for k, v in overrides.items()):
        return run
    from pushrec_cosim.study.resolve import resolve_run
    from pushrec_cosim.study.schema import MethodFile, RunFile

    sc, m = d["scenario"], d["method"]
    spec: dict[str, Any] = {
        "scenario": {"environment": sc["environment"], "initial_posture": sc["initial_posture"],
                     "initial_com_ahead_m": sc["initial_com_ahead_m"],
                     "duration": sc["duration"],
                     "push": {k: sc["push"][k] for k in ("link", "force", "onset", "duration")}},
        "method": {k: m[k] for k in MethodFile.model_fields},
        "plant": {k: d["plant"][k] for k in ("time_step", "solver_iterations",
                                             "self_collision", "tissue_stiffness",
                                             "tissue_damping", "muscle_max_speed",
                                             "muscle_curvature")},
    }
    for key, value in overrides.items():
        *path, last = key.split(".")
        node = spec
        for p in path:
            node = node[p]
        node[last] = list(value) if isinstance(value, tuple) else value
    try:
        spec_file = RunFile.model_validate(spec)
    except Exception as exc:  # pydantic's ValidationError: name the FMU parameters
        raise StudySpecError(" ".join(str(exc).split()), file=_FILE) from None
    return resolve_run(spec_file, _Environments(run), file=_FILE)


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, list | tuple) or isinstance(b, list | tuple):
        return list(a) == list(b)
    return a == b
