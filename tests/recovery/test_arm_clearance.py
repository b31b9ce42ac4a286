"""The push grid's diverged runs of session 6 with and without the arm-body clearance."""

import pytest

from pushrec_cosim.recovery.loop import run_recovery
from pushrec_cosim.study import load_study


def _grid_run(link, direction_deg, magnitude_N, arm_clearance_m):
    run = next(r for r in load_study("studies/benchmarks/push_grid.toml").runs()
               if r.scenario.push.link == link and r.scenario.push.direction_deg == direction_deg
               and r.scenario.push.magnitude == pytest.approx(magnitude_N))
    c = run.method.controller.model_copy(update={"arm_clearance_m": arm_clearance_m})
    # session 6's plant: without the muscles' force-velocity relation (session 9), which
    # alone turns this divergence into a fall; the test is about the clearance
    plant = run.plant.model_copy(update={"muscle_max_speed": 0.0})
    return run.model_copy(update={"method": run.method.model_copy(update={"controller": c}),
                                  "plant": plant})


@pytest.mark.slow
def test_the_arm_hit_by_the_trunk_no_longer_diverges():
    """Pelvis push of 100 N s at 225°: without the clearance the abdomen hits the right upper
    arm with 3.5-4.7 kN and the right wrist passes 100 rad/s at 0.52 s (docs/robustness.md);
    with it the VH recovered and no joint passes 60 rad/s. Since session 10's plant fix (the
    links' friction 1.0 instead of 0.5) neither diverges: both fall (pelvis below 0.6 m),
    without the clearance at a 55 rad/s peak joint speed, with it at 33 rad/s."""
    off = run_recovery(_grid_run("pelvis", 225.0, 1000.0, 0.0), stop_early=True).summary
    on = run_recovery(_grid_run("pelvis", 225.0, 1000.0, 0.05), stop_early=True).summary
    assert not off["recovered"]
    assert on["outcome"] != "diverged"
    assert on["diagnostics"]["peak_joint_speed_rad_s"] < 60.0
