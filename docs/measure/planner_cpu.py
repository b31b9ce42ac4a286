"""CPU and wall time of the planner's bench cases, medians of N warm calls (any tree).

    PYTHONPATH=. python docs/measure/planner_cpu.py [N]

The cases of ``pushrec bench planner`` (Tables III-V, one limb; the wall case with
``limb = "auto"``). The process's CPU time (``time.process_time``) is steadier than the
wall time on a shared machine. Prints one line per case: medians (ms), the plan's limb
and P, and the number of candidate NLPs one call solved (``build_nlp`` calls: a candidate
the braking bound rejects reaches none).
"""

from __future__ import annotations

import sys
import time

import numpy as np


def main(n: int = 5) -> None:
    """Print the medians of every case (module docstring)."""
    from pushrec_cosim.bench.planner import HAND_CASE, paper_cases
    from pushrec_cosim.model.environment import load_environment
    from pushrec_cosim.simple_model import support_change_nlp as nlp
    from pushrec_cosim.simple_model.api import plan

    cases = [(c[0], c[1], c[2], c[3], "left_foot") for c in paper_cases()]
    cases.append((*HAND_CASE, "auto"))
    for name, env_name, com, vel, limb in cases:
        env = load_environment(env_name)
        plan(env, com, vel, limb=limb)  # warm-up
        wall, cpu = [], []
        for _ in range(n):
            t0, c0 = time.perf_counter(), time.process_time()
            p = plan(env, com, vel, limb=limb)
            wall.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
        before = _count_solves(nlp)
        plan(env, com, vel, limb=limb)
        n_nlp = _count_solves(nlp) - before
        print(f"{name}: wall {np.median(wall) * 1e3:.1f} ms, cpu {np.median(cpu) * 1e3:.1f} ms "
              f"(median of {n}), limb {p.limb}, P {np.round(p.P, 9).tolist()}, "
              f"candidate NLPs solved {n_nlp}")


_CALLS = [0]


def _count_solves(nlp) -> int:
    """Calls of ``solve_candidate`` that reached the NLP (wrapped once, counted since)."""
    if not getattr(nlp, "_counted", False):
        real = nlp.build_nlp

        def build(*args, **kwargs):
            _CALLS[0] += 1
            return real(*args, **kwargs)

        nlp.build_nlp = build
        nlp._counted = True
    return _CALLS[0]


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
