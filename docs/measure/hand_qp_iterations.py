"""docs/planner.md (session 9): the wall study's outcomes and QP iterations per approach weight.

    PYTHONPATH=. python docs/measure/hand_qp_iterations.py [WEIGHT | off]

Runs the 9 runs of ``studies/hands/wall_push.toml`` in process, one after the other, with
the hand approach damper's slack weight set to WEIGHT (J per (m/s^2)^2; default: the
default's; ``off``: no damper), and prints per run the outcome, the stop time and the
QP solver's iterations per control step (median, 99th percentile, largest).
"""

from __future__ import annotations

import dataclasses
import sys

import numpy as np


def main(arg: str | None) -> None:
    """Print one line per run (module docstring)."""
    import pushrec_cosim.wbc.controller as wc
    from pushrec_cosim.recovery import run_recovery
    from pushrec_cosim.study import load_study
    from pushrec_cosim.wbc.approach import ApproachParams

    if arg == "off":
        approach = ApproachParams(touch_speed_m_s=0.0)
    elif arg is not None:
        approach = ApproachParams(weight=float(arg))
    else:
        approach = ApproachParams()
    from_run = wc.ControllerParams.from_run.__func__    # type: ignore[attr-defined]
    wc.ControllerParams.from_run = classmethod(         # type: ignore[method-assign]
        lambda cls, run: dataclasses.replace(from_run(cls, run), hand_approach=approach))
    iterations: list[int] = []
    step = wc.WholeBodyController.step

    def counted(self, *args, **kwargs):
        out = step(self, *args, **kwargs)
        iterations.append(out.result.iterations)
        return out

    wc.WholeBodyController.step = counted               # type: ignore[method-assign]
    for run in load_study("studies/hands/wall_push.toml").runs():
        iterations.clear()
        s = run_recovery(run).summary
        it = np.array(iterations)
        print(f"{run.scenario.push.magnitude * run.scenario.push.duration:.0f} N s, {run.scenario.environment}: "
              f"recovered {s['recovered']}, stop {s['time_to_stop_s']}, iterations median "
              f"{np.median(it):.0f} p99 {np.percentile(it, 99):.0f} max {it.max()}"
              f"{'' if s['recovered'] else ', ' + str(s.get('fall_reason'))[:70]}",
              flush=True)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
