"""Per-axis and boolean comparisons of a run with its study's [reference]."""

import pytest

from pushrec_cosim.report.comparison import compare_run, format_table

#: arbitrary (not the paper's): the comparison is tested on its own
REF = {"recovered": {"value": True, "tol": 0.0},
       "P": {"value": [-0.25, -0.5, 0.0], "tol": 0.15}}


def test_vectors_per_axis_and_booleans_by_equality():
    run = {"point": 0, "key": "k", "status": "done", "recovered": False,
           "P": [-0.375, -0.345, 0.0]}
    rows = {(r.quantity, r.axis): r for r in compare_run("s", run, REF)}
    rec = rows[("recovered", "")]
    assert rec.boolean and not rec.ok and (rec.paper, rec.ours) == (1.0, 0.0)
    assert rows[("P", "x")].ok and rows[("P", "z")].ok   # x: -0.125, within 0.15
    assert not rows[("P", "y")].ok and rows[("P", "y")].diff == pytest.approx(0.155)
    table = format_table(list(rows.values()))
    line = next(ln for ln in table.splitlines() if "recovered" in ln)
    assert line.split()[4:8] == ["true", "false", "-", "-"]


def test_a_recovered_run_meets_the_boolean_reference():
    run = {"point": 0, "key": "k", "status": "done", "recovered": True,
           "P": [-0.25, -0.5, 0.0]}
    assert all(r.ok for r in compare_run("s", run, REF))
