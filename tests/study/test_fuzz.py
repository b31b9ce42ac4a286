"""Fuzzing the study and environment files (hypothesis): bad input never gives a traceback.

Random mutations of the shipped files, on the parsed tables (a key removed or added, a
value replaced by another type, NaN/inf, huge or negative numbers, unicode, empty tables)
and on the bytes (truncation, a BOM, bytes replaced, not UTF-8). Every mutant either loads
(a valid study) or raises :class:`StudySpecError` naming the file: the CLI's one line and
exit 2, before anything is written. Most cases validate in process (fast); a few go
through ``pushrec study run`` in a subprocess. The fast suite runs 300 cases, the slow
test 600 more (CI runs both).
"""

from __future__ import annotations

import copy
import json
import math
import subprocess
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from study.util import REPO, cli_env, pushrec

from pushrec_cosim.errors import StudySpecError
from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.study import load_study

STUDIES = sorted(p for p in (REPO / "studies").rglob("*.toml")
                 if "environments" not in p.parts)
ENVIRONMENTS = sorted((REPO / "studies" / "environments").glob("*.toml"))
SEEDS = STUDIES + ENVIRONMENTS

ODD_VALUES = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 1e12, -1.0, -1e-9, 0.0,
                     0, -1, 10**18, True, False, "", "0.2", "nan", "env1", "ünïcødé ☃",
                     "a" * 500, [], [1.0], [0.0, 0.0, 0.0], [math.nan, 0.0, 1.0], {},
                     {"low": 1.0, "high": 0.0}, {"x": 1}]),
    st.floats(allow_nan=True, allow_infinity=True), st.integers(), st.text(max_size=20),
    st.lists(st.floats(), max_size=4))


def _toml(x: object) -> str:
    """TOML text of a value (tables inline), NaN and inf included."""
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        return "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf") if math.isinf(x) \
            else repr(x)
    if isinstance(x, str):
        return json.dumps(x)
    if isinstance(x, list):
        return "[" + ", ".join(_toml(v) for v in x) + "]"
    if isinstance(x, dict):
        return "{" + ", ".join(f"{json.dumps(str(k))} = {_toml(v)}" for k, v in x.items()) + "}"
    raise TypeError(type(x))


def dumps(doc: dict) -> str:
    """A TOML document whose top-level tables are written inline."""
    return "".join(f"{json.dumps(str(k))} = {_toml(v)}\n" for k, v in doc.items())


def _paths(x: object, prefix: tuple = ()) -> list[tuple]:
    out = [prefix] if prefix else []
    if isinstance(x, dict):
        for k, v in x.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(x, list):
        for i, v in enumerate(x):
            out += _paths(v, (*prefix, i))
    return out


@st.composite
def mutated_tables(draw, seed: Path) -> str:
    doc = tomllib.loads(seed.read_text())
    for _ in range(draw(st.integers(1, 3))):
        paths = _paths(doc)
        if not paths:
            break
        *parent_path, last = draw(st.sampled_from(paths))
        parent = doc
        for part in parent_path:
            parent = parent[part]
        action = draw(st.sampled_from(["replace", "replace", "delete", "extra"]))
        if action == "delete":
            del parent[last]
        elif action == "extra" and isinstance(parent, dict):
            parent[draw(st.sampled_from(["colour", "Duration", "é", "step_time "]))] = \
                copy.deepcopy(draw(ODD_VALUES))
        else:
            parent[last] = copy.deepcopy(draw(ODD_VALUES))  # the samples are shared
    return dumps(doc)


@st.composite
def mutated_bytes(draw, seed: Path) -> bytes:
    raw = seed.read_bytes()
    action = draw(st.sampled_from(["truncate", "bom", "replace", "latin1", "insert"]))
    i = draw(st.integers(0, len(raw)))
    if action == "truncate":
        return raw[:i]
    if action == "bom":
        return b"\xef\xbb\xbf" + raw[:i] + raw[i:]
    if action == "latin1":
        return raw[:i] + b"\xe9\xff" + raw[i:]
    chunk = draw(st.binary(min_size=1, max_size=4))
    return raw[:i] + chunk + raw[i + (len(chunk) if action == "replace" else 0):]


@st.composite
def mutants(draw) -> tuple[Path, bytes]:
    seed = draw(st.sampled_from(SEEDS))
    if draw(st.booleans()):
        return seed, draw(mutated_tables(seed)).encode()
    return seed, draw(mutated_bytes(seed))


def _check_in_process(seed: Path, data: bytes, tmp: Path) -> None:
    is_env = seed in ENVIRONMENTS
    path = tmp / seed.name
    path.write_bytes(data)
    try:
        if is_env:
            load_environment(path)
        else:
            # a relative environment path of the shipped study resolves as before
            text = data.replace(b'environment = "../environments/',
                                b'environment = "' + str(seed.parent.parent).encode()
                                + b'/environments/')
            path.write_bytes(text)
            load_study(path, max_runs=2000)
        event("valid")
    except StudySpecError as exc:
        assert exc.file is not None and str(exc).strip(), exc
        event(f"refused: {exc.key or 'file'}"[:40])
    before = sorted(p.name for p in tmp.iterdir())
    assert before == [seed.name], before  # validation writes nothing


_SETTINGS = dict(deadline=None, derandomize=True, database=None,
                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                        HealthCheck.function_scoped_fixture])


@settings(max_examples=300, **_SETTINGS)
@given(mutants())
def test_mutants_load_or_are_refused_in_one_line(tmp_path_factory, mutant):
    _check_in_process(*mutant, tmp_path_factory.mktemp("fuzz"))


@pytest.mark.slow
@settings(max_examples=600, **{**_SETTINGS, "derandomize": False})
@given(mutants())
def test_many_mutants(tmp_path_factory, mutant):
    _check_in_process(*mutant, tmp_path_factory.mktemp("fuzz"))


@settings(max_examples=3, **_SETTINGS)
@given(st.sampled_from(STUDIES).flatmap(lambda s: mutated_tables(s).map(lambda t: (s, t))))
def test_mutants_on_the_command_line(tmp_path_factory, mutant):
    seed, text = mutant
    tmp = tmp_path_factory.mktemp("cli")
    path = tmp / seed.name
    path.write_text(text.replace('environment = "../environments/',
                                 f'environment = "{seed.parent.parent}/environments/'))
    out = tmp / "out"
    proc = subprocess.run(pushrec("study", "run", str(path), "--out", str(out),
                                  "--max-runs", "40"),
                          capture_output=True, text=True, timeout=600,
                          env=cli_env("pushrec_cosim.study.standin:run"))
    assert "Traceback" not in proc.stderr
    assert proc.returncode in (0, 2), proc.stderr
    if proc.returncode == 2:
        assert len(proc.stderr.strip().splitlines()) == 1 and not out.exists()
    else:
        assert (out / "results.parquet").is_file()
