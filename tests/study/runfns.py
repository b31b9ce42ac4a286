"""Run functions for the study tests (the closed-loop run does not exist yet).

Selected with ``PUSHREC_RUN_FN=study.runfns:NAME`` (``tests/`` is on ``sys.path``). All
wrap the stand-in point mass (:mod:`pushrec_cosim.study.standin`): a pushed inverted
pendulum with a capture-point stepping rule, so larger impulses fall. Each execution is
appended (one line, the run key) to the file named by ``PUSHREC_TEST_LOG`` if set.
"""

from __future__ import annotations

import os
import time

from pushrec_cosim.errors import PlannerInfeasible
from pushrec_cosim.study.standin import simulate

#: Runs with this step time misbehave in the variants below.
BAD_STEP_TIME = 0.25


def _log(run) -> None:
    path = os.environ.get("PUSHREC_TEST_LOG")
    if path:
        fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, f"{run.key}\n".encode())
        finally:
            os.close(fd)


def pointmass(run):
    out = simulate(run)
    _log(run)
    return out


def infeasible(run):
    """The planner is forced infeasible for step_time = BAD_STEP_TIME."""
    if run.method.step_time == BAD_STEP_TIME:
        raise PlannerInfeasible("no stabilising foot position on the reachable patches "
                                "(forced by the test)", reason="no_feasible_P")
    return pointmass(run)


def crash(run):
    """The worker process dies (as a segfault would) for step_time = BAD_STEP_TIME."""
    if run.method.step_time == BAD_STEP_TIME:
        os._exit(3)
    return pointmass(run)


def bug(run):
    """A plain bug (not a PushRecError) for step_time = BAD_STEP_TIME."""
    if run.method.step_time == BAD_STEP_TIME:
        raise ZeroDivisionError("division by zero in the test run function")
    return pointmass(run)


def sleepy(run):
    """Slow enough to be killed in the middle of a study."""
    time.sleep(float(os.environ.get("PUSHREC_TEST_SLEEP", "0.25")))
    return pointmass(run)


def pid(run):
    """Records the worker's pid in the summary (to see workers being recycled)."""
    out = simulate(run)
    out.summary["worker_pid"] = os.getpid()
    return out


def noisy(run):
    """Prints on stdout, from Python and from C (as pybullet does)."""
    print("chatter from the run function")
    os.write(1, b"chatter from C\n")
    return pointmass(run)


def mixed(run):
    """An extra summary field whose type changes from run to run."""
    out = simulate(run)
    out.summary["note"] = 1.5 if run.method.step_time == BAD_STEP_TIME else "text"
    return out


def fake_loop(run):
    """The closed loop (planner, controller, step protocol) on the fake plant: the real
    time-series columns at a fraction of PyBullet's cost. The VH is held standing; its COM
    moves off at the push's impulse / mass (decaying in 0.5 s), so the planner plans."""
    import json

    from pushrec_cosim.plant.factory import plant_for_run
    from pushrec_cosim.recovery import run_recovery
    from pushrec_cosim.study.outcome import RunOutcome

    _log(run)
    push = run.scenario.push
    vel = [f * push.duration / 79.0 for f in push.force]
    engine = json.dumps({"engine": "fake", "com_velocity_world": vel, "decay_time_s": 0.5})
    res = run_recovery(run, plant=plant_for_run(run, engine=engine))
    return RunOutcome(summary={**res.summary, "plans": res.plans}, timeseries=res.timeseries)
