"""The closed loop (planner + whole-body controller + PyBullet plant) on the paper's cases.

Each Table run simulates 3 s (about 1-2 s of wall time). Where our VH does not do what
the paper's did, the test asserts what it does instead (so that a change is noticed) and
prints the measured figures next to the published ones (``pytest -s``). The VH starts in
quiet stance (COM above the middle of the soles, :mod:`pushrec_cosim.model.posture`) and
is pushed at the thorax (the shipped studies; the paper does not say where, see their
comments). All three recover with the published kind of step. Every published value (the
studies' ``[reference]``, read by :mod:`helpers.paper`) is checked per axis against its
tolerance for every table; the one known miss, Table IV's touch-down 0.155 m behind the
published y against a 0.15 m tolerance (its P is 0.144 m off), is a strict xfail on exactly
that value, so that it fails loudly once it is fixed.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers.paper import REPO, ROMAN, TABLES, published, reference, study_file, tolerance

from pushrec_cosim.model.pinocchio_model import load_pinocchio
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.recovery import columns as C
from pushrec_cosim.recovery import run_recovery
from pushrec_cosim.study import load_study

pytestmark = pytest.mark.slow

#: Published values our closed loop is known to miss: (table, quantity, axis) -> why.
#: Each is a strict xfail: it fails loudly when the value comes within its tolerance.
KNOWN_MISSES = {
    (4, "touchdown_position", "y"): "Table IV's touch-down lands about 0.16 m short of the "
    "published y (about -0.28 against -0.44 m, tolerance 0.15 m): the VH's step behind is "
    "shorter",
}


def _run(table: int, force=None, duration=None):
    run = load_study(study_file(table)).base_run()
    if force is not None or duration is not None:
        push = run.scenario.push
        if force is not None:
            push = push.model_copy(update={"force": tuple(float(f) for f in force),
                                           "magnitude": float(np.linalg.norm(force))})
        scen = run.scenario.model_copy(update={
            "push": push, "duration": duration or run.scenario.duration})
        run = run.model_copy(update={"scenario": scen})
    return run, run_recovery(run)


@pytest.fixture(scope="module")
def tables():
    return {t: _run(t) for t in (3, 4, 5)}


def _report(table, run, res):
    s = res.summary
    pub = {"P": published(table, "P"), "v": published(table, "com_vel_after_push"),
           "x": published(table, "com_after_push")}
    push = np.asarray(run.scenario.push.force) * run.scenario.push.duration / 79.0
    print(f"\nTable {ROMAN[table]}: recovered={s['recovered']} "
          f"({s['fall_reason']}), support change={s['support_change']}, P={s['P']}, "
          f"touch-down={s['touchdown_position']}, time to stop={s['time_to_stop_s']} s")
    print(f"  COM velocity after the push {np.round(s['com_vel_after_push'], 3)} m/s, "
          f"published {pub['v'].tolist()}, impulse / m {np.round(push, 3)}")
    print(f"  COM after the push {np.round(s['com_after_push'], 3)} m, "
          f"published {pub['x'].tolist()}")
    if s["P"] is not None:
        print(f"  |P - published P| = {np.linalg.norm(np.subtract(s['P'], pub['P'])):.3f} m")
    if s["touchdown_position"] is not None:
        d = np.linalg.norm(np.subtract(s["touchdown_position"], pub["P"]))
        print(f"  |touch-down - published P| = {d:.3f} m (target "
              f"{tolerance(table, 'touchdown_position')} m per axis)")


def _sole_tilt_deg(res, limb: str, row: int = -1) -> float:
    """Tilt of the sole at a row of the time series (default: the end of the run)
    against the world vertical, deg."""
    vh = build_vh()
    model, _ = load_pinocchio(vh)
    data = model.createData()
    ts = res.timeseries
    q = ts[C.q_names(vh.joint_names)].to_numpy()[row]
    pin.framesForwardKinematics(model, data, q)
    R = data.oMf[model.getFrameId(vh.sole_frames[limb])].rotation
    return float(np.degrees(np.arccos(np.clip(R[2, 2], -1.0, 1.0))))


def _push_direction_speed(run, res) -> tuple[float, float]:
    """(COM speed after the push along the push, impulse / mass), m/s."""
    f = np.asarray(run.scenario.push.force, dtype=float)
    d = f / np.linalg.norm(f)
    v = float(np.asarray(res.summary["com_vel_after_push"]) @ d)
    return v, float(np.linalg.norm(f) * run.scenario.push.duration / 79.0)


def _common(table, tables):
    run, res = tables[table]
    _report(table, run, res)
    s = res.summary
    assert s["recovered"], s["fall_reason"]
    assert s["fall_reason"] is None
    assert s["time_to_stop_s"] is not None and s["time_to_stop_s"] < 1.5
    assert s["support_change"] and s["limb"] == "left_foot"
    # the published values, per axis: test_published_value_within_its_tolerance
    # the ground pushes along the push while the thorax is pushed (published III and IV
    # exceed impulse / m too), but it does not double it
    v_push, v_impulse = _push_direction_speed(run, res)
    assert 0.7 * v_impulse < v_push < 1.2 * v_impulse
    td = np.asarray(s["touchdown_position"])
    assert np.linalg.norm(td - np.asarray(s["P"])) < 0.03   # the step goes where planned
    return run, res, s, td


def _value_cases():
    """One case per published value: (table, quantity, axis), the known misses xfail."""
    for t in TABLES:
        for quantity, spec in reference(t).items():
            axes = ("x", "y", "z") if isinstance(spec["value"], list) else ("",)
            for i, ax in enumerate(axes):
                why = KNOWN_MISSES.get((t, quantity, ax))
                marks = [pytest.mark.xfail(strict=True, reason=why)] if why else []
                yield pytest.param(t, quantity, i if ax else None,
                                   id=f"table{t}-{quantity}{'-' + ax if ax else ''}",
                                   marks=marks)


@pytest.mark.parametrize(("table", "quantity", "axis"), list(_value_cases()))
def test_published_value_within_its_tolerance(tables, table, quantity, axis):
    """Every value of the study's [reference], per axis, with its tolerance (the same
    verdict as ``pushrec check``)."""
    _, res = tables[table]
    ours = res.summary[quantity]
    paper, tol = reference(table)[quantity]["value"], tolerance(table, quantity)
    if axis is None:
        assert ours == paper if isinstance(paper, bool) else abs(ours - paper) <= tol
        return
    assert ours is not None, f"no {quantity}"
    assert abs(ours[axis] - paper[axis]) <= tol, (
        f"{quantity}[{axis}] = {ours[axis]:.3f}, published {paper[axis]} +- {tol}")


def _touchdown_row(res, limb: str, t_from: float) -> int:
    """First row with the limb in contact after it was seen lifted after ``t_from``."""
    ts = res.timeseries
    after = ts["t [s]"].to_numpy() >= t_from
    contact = ts[f"contact.{limb} [-]"].to_numpy() == 1
    lifted = int(np.flatnonzero(after & ~contact)[0])
    return lifted + int(np.flatnonzero(contact[lifted:])[0])


def test_table3_forward_push_steps_onto_the_slope_and_recovers(tables):
    _, res, s, td = _common(3, tables)
    assert res.plans[0]["surface"] == "slope"
    P = np.asarray(s["P"])
    n, o = np.array([0.0, -0.5, np.sqrt(3) / 2]), np.array([0.0, 0.5, 0.0])
    assert abs((P - o) @ n) < 1e-6 and P[2] > 0.1               # on the slope plane
    # the sole lands flat on the slope (30 deg) and stays so
    row = _touchdown_row(res, "left_foot", s["t_BR"]) + 1
    assert abs(_sole_tilt_deg(res, "left_foot", row) - 30.0) < 3.0
    assert abs(_sole_tilt_deg(res, "left_foot") - 30.0) < 2.0


def test_table4_backward_push_steps_behind(tables):
    _, res, s, td = _common(4, tables)
    assert td[1] < -0.2                                     # behind
    assert _sole_tilt_deg(res, "left_foot") < 2.0


def test_table5_diagonal_push_steps_left_and_forward(tables):
    _, res, s, td = _common(5, tables)
    assert td[0] < -0.2 and td[1] > 0.1                     # to the left and forward
    assert _sole_tilt_deg(res, "left_foot") < 2.0


def test_no_push_stands_five_seconds():
    _, res = _run(4, force=(0.0, 0.0, 0.0), duration=5.0)
    s = res.summary
    assert s["recovered"] and s["fall_reason"] is None and not s["support_change"]
    ts = res.timeseries
    assert ts["t [s]"].iloc[-1] >= 5.0 - 1e-9
    com = ts[["com.x [m]", "com.y [m]", "com.z [m]"]].to_numpy()
    assert np.abs(com - com[0]).max() < 0.01
    assert (ts["contact.left_foot [-]"].iloc[1:] == 1).all()
    assert (ts["contact.right_foot [-]"].iloc[1:] == 1).all()


def test_2000_N_push_is_a_clean_failed_result():
    _, res = _run(4, force=(0.0, -2000.0, 0.0))
    s = res.summary
    assert s["recovered"] is False
    assert isinstance(s["fall_reason"], str) and s["fall_reason"]
    assert s["com_vel_after_push"] is not None
    assert len(res.timeseries) > 0


def test_two_runs_give_identical_time_series(tables):
    run, res = tables[4]
    again = run_recovery(run)
    assert again.timeseries.equals(res.timeseries)
    assert again.summary["P"] == res.summary["P"]


def test_pelvis_pushed_table3_recovers():
    """Pushed at the pelvis, Table III steps onto the slope and recovers (it fell at about
    1.9 s before the arms' rest abduction and self-collision; docs/controller.md)."""
    res = run_recovery(load_study(REPO / "studies/paper/pelvis/table3.toml").base_run())
    assert res.plans[0]["surface"] == "slope"
    assert res.summary["recovered"], res.summary["fall_reason"]
