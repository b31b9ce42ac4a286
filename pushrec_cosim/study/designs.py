"""Designs of experiments: from ``[design]`` to a list of design points.

A design point is ``{dotted key: value}``; applying it to the base study gives one run.
Factors are numeric keys of ``[scenario]``, ``[method]`` or ``[plant]`` (see
:func:`pushrec_cosim.study.schema.numeric_keys`), each given as a list of values or a
range ``{low, high, levels}`` (``levels`` evenly spaced values, both ends included).

Names vary too, for the keys of :data:`CATEGORICAL_KEYS` (a list of names, e.g. the push
link or the environment), in every design but ``latin_hypercube``.

* ``list``: the i-th point takes the i-th value of every factor (lists of equal length).
* ``full_factorial``: every combination, in the order the factors are written, the last
  factor varying fastest.
* ``latin_hypercube``: ``n`` points, ``seed`` required; factors are ranges without
  ``levels``; each factor's range is cut into ``n`` equal strata, each stratum used once, a
  uniform draw inside it (Python's :class:`random.Random`, reproducible across versions).
  Integer factors are rounded to the nearest integer.
* ``one_at_a_time``: the base point first, then each factor's values in turn, the other
  factors at their base values (a value equal to the base value is not repeated).

:func:`design_size` counts the points without making them (a cap is checked first);
:func:`iter_design` makes them one at a time, so a large design needs little memory.
"""

from __future__ import annotations

import itertools
import math
import random
from collections.abc import Iterator, Mapping
from typing import Any

from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.study.schema import DesignFile, FactorRange, non_numeric_keys, numeric_keys

Point = dict[str, Any]

#: Non-numeric keys a grid design may vary by name (each value checked as the run's own).
CATEGORICAL_KEYS = ("scenario.environment", "scenario.push.link", "method.limb",
                    "method.reaction")


def check_design(design: DesignFile, *, file: str | None = None) -> None:
    """Refuse factors that are not numeric run keys, and ``n``/``seed`` outside LHS."""
    types = numeric_keys()
    others = non_numeric_keys()
    for key, spec in design.factors.items():
        where = f"design.factors.{key}"
        words = isinstance(spec, list) and all(isinstance(v, str) for v in spec)
        if key in CATEGORICAL_KEYS:
            if not words or design.type == "latin_hypercube":
                raise StudySpecError("a categorical factor is a list of names in a list, "
                                     "full_factorial or one_at_a_time design", file=file,
                                     key=where, fix='e.g. ["pelvis", "thorax"]')
            continue
        if key in others:
            raise StudySpecError("is not a numeric field: factors vary numbers, and names "
                                 "only for " + ", ".join(CATEGORICAL_KEYS),
                                 file=file, key=where,
                                 fix="numeric keys: " + ", ".join(types))
        if words:
            raise StudySpecError("a numeric factor takes numbers, got names", file=file,
                                 key=where, fix="give numbers, e.g. [0.1, 0.2]")
        if key not in types:
            raise StudySpecError("unknown factor key", file=file, key=where,
                                 fix="use a dotted key among: " + ", ".join(types))
    if design.type != "latin_hypercube":
        for name in ("n", "seed"):
            if getattr(design, name) is not None:
                raise StudySpecError(f"{name} is only used by latin_hypercube designs",
                                     file=file, key=f"design.{name}", fix="remove it")


def design_size(design: DesignFile | None, *, file: str | None = None) -> int:
    """The number of points of ``design`` (before duplicates are dropped), not made.

    Refuses the same inputs as :func:`iter_design` would (ranges without levels, unequal
    list lengths, LHS without n and seed).
    """
    if design is None:
        return 1
    check_design(design, file=file)
    if design.type == "latin_hypercube":
        _lhs_columns_ok(design, file)
        return int(design.n)  # type: ignore[arg-type]
    lengths = {k: _n_values(design, k, file) for k in design.factors}
    if design.type == "list":
        _equal_lengths(lengths, file)
        return next(iter(lengths.values()))
    if design.type == "full_factorial":
        return math.prod(lengths.values())
    return 1 + sum(lengths.values())  # one_at_a_time (at most)


def expand_design(design: DesignFile | None, base: Mapping[str, Any], *,
                  file: str | None = None) -> list[Point]:
    """Design points of ``design`` as a list (see :func:`iter_design`)."""
    return list(iter_design(design, base, file=file))


def iter_design(design: DesignFile | None, base: Mapping[str, Any], *,
                file: str | None = None) -> Iterator[Point]:
    """Design points of ``design``, one at a time (``{}``: the base run alone, no design).

    Args:
        design: the validated ``[design]`` table.
        base: the base study's flat parameters (for one_at_a_time and type checks).
        file: the study file, for error messages.
    """
    if design is None:
        yield {}
        return
    design_size(design, file=file)  # every design-level error before the first point
    types = numeric_keys()
    expand = {"list": _list, "full_factorial": _full_factorial,
              "latin_hypercube": _latin_hypercube, "one_at_a_time": _one_at_a_time}
    for p in expand[design.type](design, base, file):
        yield {k: _typed(v, types.get(k, str), file, k) for k, v in p.items()}


def _n_values(design: DesignFile, key: str, file: str | None) -> int:
    spec = design.factors[key]
    if isinstance(spec, FactorRange):
        if spec.levels is None:
            raise StudySpecError(f"a range in a {design.type} design needs levels",
                                 file=file, key=f"design.factors.{key}",
                                 fix="add levels = N (N >= 2) or give a list of values")
        return spec.levels
    return len(spec)


def _equal_lengths(lengths: dict[str, int], file: str | None) -> None:
    if len(set(lengths.values())) != 1:
        key = next(k for k, n in lengths.items() if n != next(iter(lengths.values())))
        raise StudySpecError("a list design needs lists of equal length, got lengths "
                             + ", ".join(f"{k}: {n}" for k, n in lengths.items()),
                             file=file, key=f"design.factors.{key}")


def _lhs_columns_ok(design: DesignFile, file: str | None) -> None:
    if design.n is None or design.seed is None:
        missing = "n" if design.n is None else "seed"
        raise StudySpecError("missing key: latin_hypercube needs n and seed", file=file,
                             key=f"design.{missing}", fix="e.g. n = 20, seed = 1")
    for key, spec in design.factors.items():
        if not isinstance(spec, FactorRange) or spec.levels is not None:
            raise StudySpecError("latin_hypercube factors are ranges {low, high} without "
                                 "levels", file=file, key=f"design.factors.{key}")


def _typed(v: Any, kind: type, file: str | None, key: str) -> Any:
    if kind is str:
        return v
    if kind is int:
        if isinstance(v, float) and not v.is_integer():
            raise StudySpecError(f"integer field, got {v!r}", file=file,
                                 key=f"design.factors.{key}", fix="give whole numbers")
        return int(v)
    return float(v)


def _values(design: DesignFile, key: str, file: str | None) -> list[Any]:
    spec = design.factors[key]
    if isinstance(spec, FactorRange):
        n = _n_values(design, key, file)
        return [spec.low + (spec.high - spec.low) * i / (n - 1) for i in range(n)]
    return list(spec)


def _list(design: DesignFile, base: Mapping[str, Any], file: str | None
          ) -> Iterator[Point]:
    columns = {k: _values(design, k, file) for k in design.factors}
    _equal_lengths({k: len(v) for k, v in columns.items()}, file)
    n = len(next(iter(columns.values())))
    for i in range(n):
        yield {k: v[i] for k, v in columns.items()}


def _full_factorial(design: DesignFile, base: Mapping[str, Any],
                    file: str | None) -> Iterator[Point]:
    keys = list(design.factors)
    columns = [_values(design, k, file) for k in keys]
    for combo in itertools.product(*columns):
        yield dict(zip(keys, combo, strict=True))


def _latin_hypercube(design: DesignFile, base: Mapping[str, Any],
                     file: str | None) -> list[Point]:
    _lhs_columns_ok(design, file)
    rng = random.Random(design.seed)
    n = int(design.n)  # type: ignore[arg-type]
    columns: dict[str, list[float]] = {}
    for key, spec in design.factors.items():
        assert isinstance(spec, FactorRange)
        strata = list(range(n))
        rng.shuffle(strata)
        columns[key] = [spec.low + (spec.high - spec.low) * (s + rng.random()) / n
                        for s in strata]
    types = numeric_keys()
    return [{k: (round(v[i]) if types[k] is int else v[i]) for k, v in columns.items()}
            for i in range(n)]


def _one_at_a_time(design: DesignFile, base: Mapping[str, Any],
                   file: str | None) -> list[Point]:
    points: list[Point] = [{}]
    for key in design.factors:
        for v in _values(design, key, file):
            if base.get(key) is None or (v != base[key] if isinstance(v, str)
                                         else float(v) != float(base[key])):
                points.append({key: v})
    return points
