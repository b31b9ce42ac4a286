"""The planner's on-disk caches: a compiled SQP plans as the solver built in memory does;
a missing or corrupt cache entry is rebuilt silently; the cone faces read back are the
computed ones."""

from __future__ import annotations

import shutil

import casadi as ca
import numpy as np
import pytest

from pushrec_cosim.bench.planner import paper_cases
from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.simple_model import nlp_cache, support_change_nlp, wrench_cone
from pushrec_cosim.simple_model.api import plan


@pytest.fixture
def fresh(monkeypatch, tmp_path):
    """An empty cache folder and no solver built in this process (restored afterwards)."""
    monkeypatch.setenv("PUSHREC_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(support_change_nlp, "_SOLVERS", {})
    return tmp_path


def _plans():
    out = []
    for _name, env, com, vel, _published in paper_cases():
        out.append(plan(load_environment(env), com, vel))
    return out


def _same_plans(a, b, tol):
    for pa, pb in zip(a, b, strict=True):
        np.testing.assert_allclose(pa.P, pb.P, rtol=0, atol=tol)
        np.testing.assert_allclose(pa.com_world, pb.com_world, rtol=0, atol=tol)
        np.testing.assert_allclose(pa.times_s, pb.times_s, rtol=0, atol=tol)


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
def test_compiled_sqp_plans_as_the_solver_built_in_memory(fresh, monkeypatch):
    monkeypatch.setattr(nlp_cache, "schedule_compile", lambda solver, dig: None)
    built = _plans()  # every SQP built in memory
    solvers = dict(support_change_nlp._SOLVERS)
    assert solvers and {s.sqp_source for s in solvers.values()} == {"memory"}
    monkeypatch.undo()
    monkeypatch.setenv("PUSHREC_CACHE_DIR", str(fresh))
    for s in solvers.values():
        lib = nlp_cache.schedule_compile(s.sqp, s.digest, wait=True)
        assert lib is not None and lib.is_file()
    monkeypatch.setattr(support_change_nlp, "_SOLVERS", {})
    compiled = _plans()
    assert {s.sqp_source for s in support_change_nlp._SOLVERS.values()} == {"compiled"}
    assert all("ipopt" not in vars(s) for s in support_change_nlp._SOLVERS.values())
    # ... and no CasADi graph: the structure's record (names, bounds, trajectory) is read
    assert all("graph" not in vars(s) for s in support_change_nlp._SOLVERS.values())
    _same_plans(built, compiled, 1e-9)


def test_a_corrupt_library_is_removed_and_the_solver_built(fresh, monkeypatch):
    monkeypatch.setattr(nlp_cache, "schedule_compile", lambda solver, dig: None)
    s = support_change_nlp.build_nlp((16,), 16, 4, 4, "last_period")
    lib = nlp_cache.folder() / f"{s.digest}.so"
    lib.parent.mkdir(parents=True)
    lib.write_bytes(b"not a shared library")
    assert isinstance(s.sqp, ca.Function)
    assert s.sqp_source == "memory" and not lib.exists()


def test_cache_off_reads_and_writes_nothing(fresh, monkeypatch):
    monkeypatch.setenv("PUSHREC_CACHE", "off")
    s = support_change_nlp.build_nlp((16,), 16, 4, 4, "last_period")
    assert nlp_cache.schedule_compile(s.sqp, s.digest) is None
    assert s.sqp_source == "memory" and not any(fresh.iterdir())


def test_cone_faces_from_disk_are_the_computed_ones(fresh, monkeypatch):
    v = ((-0.045, -0.05), (0.045, -0.05), (0.045, 0.17), (-0.045, 0.17))
    first = wrench_cone._faces_on_disk(v, 0.8, 4)  # computed and written
    files = list((fresh / "cone_faces").iterdir())
    assert len(files) == 1
    np.testing.assert_array_equal(wrench_cone._faces_on_disk(v, 0.8, 4), first)
    files[0].write_bytes(b"garbage")  # corrupt: recomputed and rewritten
    np.testing.assert_array_equal(wrench_cone._faces_on_disk(v, 0.8, 4), first)
    monkeypatch.setenv("PUSHREC_CACHE", "off")
    np.testing.assert_array_equal(
        wrench_cone._faces_on_disk(v, 0.8, 4),
        wrench_cone.cone_faces(wrench_cone.corner_generators_local(np.array(v), 0.8, 4)))


def test_a_corrupt_structure_record_is_rebuilt(fresh, monkeypatch):
    monkeypatch.setattr(nlp_cache, "schedule_compile", lambda solver, dig: None)
    s = support_change_nlp.build_nlp((16,), 16, 4, 4, "last_period")
    names, traj = s.names, s.traj   # no record yet: the graph is built and its record written
    record = nlp_cache.folder() / f"{s.digest}.json"
    assert "graph" in vars(s) and record.is_file()
    fine = support_change_nlp._Solvers(s.key)
    assert fine.names == names and fine.traj.size1_in(0) == traj.size1_in(0)
    assert "graph" not in vars(fine)     # read back from the record
    record.write_text('{"names": ["X0"], "n_eq": 3, "n_g": 2, "traj": "garbage"}')
    again = support_change_nlp._Solvers(s.key)
    assert again.names == names and "graph" in vars(again) and record.is_file()
