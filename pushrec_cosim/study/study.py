"""Load a study file: validate it once, expand its design, resolve every run.

``load_study(path)`` reads the TOML, validates it against :mod:`~pushrec_cosim.study.schema`
(types, unknown keys), checks the cross-field rules (:mod:`~pushrec_cosim.study.resolve`)
on the base study and on every design point, and returns a frozen :class:`Study`. A design
larger than ``max_runs`` (:data:`DEFAULT_MAX_RUNS`) is refused before any point is made;
one larger than :data:`IN_MEMORY_RUNS` is validated point by point and made again, one
point at a time, whenever its runs are iterated. Any problem raises
:class:`~pushrec_cosim.errors.StudySpecError` naming the file, the dotted key, the bad value
and what is allowed; nothing is written anywhere.
"""

from __future__ import annotations

import os
from collections.abc import Container, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from pushrec_cosim.config import defaults as D
from pushrec_cosim.config.run import ResolvedRun
from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.spec_errors import pydantic_error_to_spec_error, read_toml
from pushrec_cosim.study.designs import Point, design_size, iter_design
from pushrec_cosim.study.outcome import RUN_FIELDS
from pushrec_cosim.study.resolve import EnvironmentCache, resolve_run
from pushrec_cosim.study.schema import RunFile, StudyFile

#: The run function used when neither ``PUSHREC_RUN_FN`` nor ``[study] run_fn`` is set.
DEFAULT_RUN_FN = "pushrec_cosim.run:run"
#: Environment variable that overrides the run function (``module:function``), e.g. to run
#: a study with the stand-in ``pushrec_cosim.study.standin:run`` or a test double.
RUN_FN_ENV = "PUSHREC_RUN_FN"

_SKIP = ("list", "range")  # discriminator tags of a factor: not user keys
#: The factor whose levels may be environment files, relative to the study file.
ENV_FACTOR = "scenario.environment"
_FIX = "see the schema in pushrec_cosim/study/schema.py"


#: Designs with more runs are refused unless the caller raises the cap (``--max-runs``).
DEFAULT_MAX_RUNS = D.MAX_RUNS
#: Designs up to this many runs are kept in memory; larger ones are made again each time
#: they are iterated (memory stays bounded, a point costs about 1 ms to resolve).
IN_MEMORY_RUNS = 10_000


@dataclass(frozen=True)
class Study:
    """A validated study. Build it with :func:`load_study`.

    Attributes:
        file: the study file (or ``None`` when built from a mapping).
        spec: the validated file content (defaults filled in).
        n_runs: the number of distinct runs (design points repeating a run dropped).
    """

    file: str | None
    spec: StudyFile
    n_runs: int
    _base: ResolvedRun = field(repr=False)
    _source: _Design = field(repr=False)
    _kept: tuple[tuple[Point, ResolvedRun], ...] | None = field(repr=False)

    @property
    def name(self) -> str:
        """The study's name (``[study] name``)."""
        return self.spec.study.name

    @property
    def factors(self) -> list[str]:
        """The design's factors, dotted keys ([] without a design)."""
        return list(self.spec.design.factors) if self.spec.design else []

    @property
    def reference(self) -> dict[str, dict[str, Any]]:
        """The checked ``[reference]`` values as plain mappings: field -> ``{value, tol}``."""
        return {k: {"value": v.value, "tol": v.tol} for k, v in self.spec.reference.items()
                if v.check}

    @property
    def published(self) -> dict[str, dict[str, Any]]:
        """Every ``[reference]`` value, checked or not: key -> ``{value, tol, check}``."""
        return {k: v.model_dump() for k, v in self.spec.reference.items()}

    @property
    def points(self) -> tuple[Point, ...]:
        """The design points (``{dotted key: value}``), one per run, in design order."""
        return tuple(p for p, _ in self.iter_runs())

    def base_run(self) -> ResolvedRun:
        """The base study without any design point applied."""
        return self._base

    def runs(self) -> list[ResolvedRun]:
        """One run per design point (a point repeating an earlier run is dropped)."""
        return [r for _, r in self.iter_runs()]

    def iter_runs(self, keys: Container[str] | None = None
                  ) -> Iterator[tuple[Point, ResolvedRun]]:
        """(design point, run) pairs in design order, made one at a time for a large design.

        ``keys``: only the runs with these keys (a large design resolves only those).
        """
        if self._kept is not None:
            yield from ((p, r) for p, r in self._kept if keys is None or r.key in keys)
            return
        for (i, point), key in zip(self._source.kept_points(), self._source.keys,
                                   strict=True):
            if keys is None or key in keys:
                yield point, self._source.resolve(i, point)

    def iter_keys(self) -> Iterator[tuple[Point, str]]:
        """(design point, run key) pairs in design order, cheap even for a large design."""
        if self._kept is not None:
            yield from ((p, r.key) for p, r in self._kept)
            return
        yield from zip((p for _, p in self._source.kept_points()), self._source.keys,
                       strict=True)

    def to_toml(self) -> str:
        """The resolved study as TOML (loads back to the same runs).

        Every default is written out, a relative environment path made absolute (the
        scenario's and the design's levels: the run keys do not change).
        """
        from pushrec_cosim.study.toml_out import dumps

        def absolute(env: Any) -> Any:
            if self.file and isinstance(env, str) and (env.endswith(".toml") or "/" in env):
                return str((Path(self.file).parent / env).resolve())
            return env

        data = self.spec.model_dump(exclude_none=True)
        data["scenario"]["environment"] = absolute(data["scenario"]["environment"])
        factors = (data.get("design") or {}).get("factors") or {}
        if isinstance(factors.get(ENV_FACTOR), list):
            factors[ENV_FACTOR] = [absolute(v) for v in factors[ENV_FACTOR]]
        order = ["study", "scenario", "method", "plant", "design", "reference"]
        return dumps({k: data[k] for k in order if data.get(k)})

    def run_fn(self) -> str:
        """``PUSHREC_RUN_FN``, else ``[study] run_fn``, else :data:`DEFAULT_RUN_FN`."""
        return os.environ.get(RUN_FN_ENV) or self.spec.study.run_fn or DEFAULT_RUN_FN


@dataclass
class _Design:
    """Makes a study's design points and resolves them (again on each iteration)."""

    spec: StudyFile
    run_part: dict[str, Any]
    base_flat: dict[str, Any]
    base_run: ResolvedRun
    envs: EnvironmentCache
    file: str | None

    keys: list[str] = field(default_factory=list)  # of the kept points, once validated
    dropped: set[int] = field(default_factory=set)  # points repeating an earlier run

    def resolve(self, i: int, point: Point) -> ResolvedRun:
        return self.base_run if not point else _apply(self.run_part, point, i, self.envs,
                                                      self.file)

    def unique(self) -> Iterator[tuple[Point, ResolvedRun]]:
        seen: set[str] = set()
        points = iter_design(self.spec.design, self.base_flat, file=self.file)
        for i, point in enumerate(points):
            run = self.resolve(i, point)
            if run.key not in seen:
                seen.add(run.key)
                yield point, run
            else:
                self.dropped.add(i)

    def validate(self) -> int:
        """Resolve every point once (errors before any work); keep only the keys."""
        self.keys = [r.key for _, r in self.unique()]
        return len(self.keys)

    def kept_points(self) -> Iterator[tuple[int, Point]]:
        points = iter_design(self.spec.design, self.base_flat, file=self.file)
        return ((i, p) for i, p in enumerate(points) if i not in self.dropped)


def load_study(path: str | Path, *, max_runs: int | None = DEFAULT_MAX_RUNS,
               base_only: bool = False) -> Study:
    """Read, validate and expand a study file (see the module docstring).

    ``max_runs``: refuse a design with more runs (``None``: no cap). ``base_only``: check
    the ``[design]`` table but do not make its points (``pushrec run``).
    """
    data = read_toml(path, "study file")
    p = Path(path)
    return parse_study(data, file=str(p), study_dir=p.parent, max_runs=max_runs,
                       base_only=base_only)


def _input_keys() -> set[str]:
    from pushrec_cosim.study.schema import non_numeric_keys, numeric_keys

    return set(numeric_keys()) | non_numeric_keys()


def parse_study(data: dict[str, Any], *, file: str | None = None,
                study_dir: Path | None = None, max_runs: int | None = DEFAULT_MAX_RUNS,
                base_only: bool = False) -> Study:
    """Validate a parsed study mapping (see :func:`load_study`)."""
    try:
        spec = StudyFile.model_validate(data)
    except ValidationError as exc:
        raise pydantic_error_to_spec_error(exc, file=file, model=StudyFile, skip=_SKIP,
                                           fix=_FIX) from None
    for name, ref in spec.reference.items():
        if name not in RUN_FIELDS and (ref.check or name not in _input_keys()):
            raise StudySpecError("not a run field", file=file, key=f"reference.{name}",
                                 fix="use one of: " + ", ".join(RUN_FIELDS) + " (or, with "
                                 "check = false, a run parameter such as scenario.push.force)")
    size = design_size(spec.design, file=file)  # counted, not made: a cap costs nothing
    if max_runs is not None and size > max_runs and not base_only:
        raise StudySpecError(
            f"the design has {size} runs, more than the limit of {max_runs}", file=file,
            key="design", fix=f"make the design smaller, or raise the limit with "
                              f"--max-runs {size} (each run takes seconds to minutes)")
    envs = EnvironmentCache(study_dir)
    base_run = resolve_run(spec, envs, file=file)
    run_part = {k: data.get(k, {}) for k in ("scenario", "method", "plant")}
    base_flat = _flatten(RunFile.model_validate(run_part).model_dump())
    source = _Design(spec, run_part, base_flat, base_run, envs, file)
    if base_only:
        return Study(file, spec, 1, base_run, source, (({}, base_run),))
    if size <= IN_MEMORY_RUNS:
        kept = tuple(source.unique())
        return Study(file, spec, len(kept), base_run, source, kept)
    n = source.validate()  # every point resolved before any work, only its key kept
    return Study(file, spec, n, base_run, source, None)


def _apply(run_part: dict[str, Any], point: Point, index: int, envs: EnvironmentCache,
           file: str | None) -> ResolvedRun:
    data = _deep_copy(run_part)
    for key, value in point.items():
        node = data
        *parents, leaf = key.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
    where = ", ".join(f"{k} = {v!r}" for k, v in point.items())
    try:
        spec = RunFile.model_validate(data)
        return resolve_run(spec, envs, file=file)
    except ValidationError as exc:
        err = pydantic_error_to_spec_error(exc, file=file, model=RunFile, skip=_SKIP)
        raise _at_point(err, index, where, file) from None
    except StudySpecError as exc:
        raise _at_point(exc, index, where, file) from None


def _at_point(err: StudySpecError, index: int, where: str, file: str | None) -> StudySpecError:
    text = str(err)
    prefix = ": ".join(x for x in (err.file, err.key) if x) + ": "
    msg = text.removeprefix(prefix)
    key = err.key
    factor = where.split(" = ")[0] if where.count(" = ") == 1 else None
    if factor and key == factor:
        key = f"design.factors.{factor}"
    return StudySpecError(f"{msg} at design point {index} ({where})", file=file, key=key)


def _deep_copy(d: Any) -> Any:
    if isinstance(d, dict):
        return {k: _deep_copy(v) for k, v in d.items()}
    if isinstance(d, list):
        return [_deep_copy(v) for v in d]
    return d


def _flatten(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out
