# ruff: noqa  (a measurement script for docs/)
"""docs/performance.md: where a Table III run's time goes, without a profiler's overhead.

usage: PYTHONPATH=. python docs/measure/loop_breakdown.py [REPEATS]

Wraps the loop's parts in wall-clock timers (about 1 us each), runs Table III in process
REPEATS times (default 3) after one warm-up and prints the mean per run of each part (the
parts nest: plant.step holds stepSimulation and setJointMotorControlArray, controller
holds dynamics, build_qp and solve, solve holds daqp; setup is the plant, the units and
the VH before the loop). Run it on two trees alternately to compare them.
"""
import collections, functools, sys, time

import pushrec_cosim.plant.pybullet_plant as pp
import pushrec_cosim.recovery.loop as loop
import pushrec_cosim.recovery.protocol as proto
import pushrec_cosim.recovery.roles as roles
import pushrec_cosim.wbc.controller as wc
import pushrec_cosim.wbc.dynamics as dy
import pushrec_cosim.wbc.qp.solvers as sv
from pushrec_cosim.recovery import run_recovery
from pushrec_cosim.study import load_study

spent = collections.Counter()


def wrap(owner, name, label):
    f = getattr(owner, name)

    @functools.wraps(f)
    def timed(*a, **k):
        t = time.perf_counter()
        try:
            return f(*a, **k)
        finally:
            spent[label] += time.perf_counter() - t
    setattr(owner, name, timed)


for owner, name, label in [
        (pp.pb, "stepSimulation", "plant: stepSimulation"),
        (pp.pb, "setJointMotorControlArray", "plant: setJointMotorControlArray"),
        (pp.PyBulletPlant, "step", "plant.step"),
        (pp.PyBulletPlant, "observe", "plant.observe"),
        (roles.ControllerUnit, "step", "controller"),
        (dy.DynamicsComputer, "compute", "controller: dynamics"),
        (wc, "build_qp", "controller: build_qp"),
        (sv.QPSolver, "solve", "controller: solve"),
        (sv.QPSolver, "_solve_daqp", "controller: solve: daqp"),
        (roles.PlannerUnit, "step", "planner"),
        (proto.RunSession, "controlled", "log"),
        (proto.RunSession, "result", "result (frame, diagnostics)"),
        (loop, "plant_for_run", "setup: plant"),
        (loop, "PlannerUnit", "setup: planner unit"),
        (loop, "ControllerUnit", "setup: controller unit")]:
    wrap(owner, name, label)

n = int(sys.argv[1]) if len(sys.argv) > 1 else 3
run = load_study("studies/paper/table3.toml").base_run()
run_recovery(run)
spent.clear()
t0 = time.perf_counter()
for _ in range(n):
    run_recovery(run)
total = (time.perf_counter() - t0) / n
print(f"{'run (total)':34s} {1e3 * total:7.1f} ms")
for label, s in sorted(spent.items()):
    print(f"{label:34s} {1e3 * s / n:7.1f} ms  {100 * s / n / total:5.1f} %")
