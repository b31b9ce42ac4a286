"""docs/planner.md (hand contacts): which solver each candidate NLP of the hand case ends in.

    PYTHONPATH=. python docs/measure/hand_nlp.py

The wall case of ``pushrec bench planner`` (env3, ``limb = "auto"``), one warm call: per
candidate that reaches the NLP (the braking bound rejects the others first), the stance
size, the CPU time (ms) and each solver call (SQP runs, the regularised SQP, then the IPOPT fallback) with its
success, return status and iteration count; then the call's total CPU time.
"""

from __future__ import annotations

import time

import numpy as np


def main() -> None:
    """Print the candidates' solver calls (module docstring)."""
    from pushrec_cosim.bench.planner import HAND_CASE
    from pushrec_cosim.model.environment import load_environment
    from pushrec_cosim.simple_model import support_change_nlp as nlp
    from pushrec_cosim.simple_model.api import plan

    calls: list[tuple] = []
    log: list[tuple] = []

    class Timed:
        """A solver whose calls are recorded in ``calls``."""

        def __init__(self, solver, name: str) -> None:
            self.solver, self.name = solver, name

        def __call__(self, **kwargs):
            c0 = time.process_time()
            out = self.solver(**kwargs)
            st = self.solver.stats()
            calls.append((self.name, round((time.process_time() - c0) * 1e3, 1),
                          st["success"], st.get("return_status"), st.get("iter_count")))
            return out

        def stats(self):
            return self.solver.stats()

    real_build, real_solve = nlp.build_nlp, nlp.solve_candidate

    def build(*args, **kwargs):
        s = real_build(*args, **kwargs)
        for name in ("sqp", "sqp_convex", "ipopt", "ipopt_warm"):
            if not isinstance(s.__dict__.get(name), Timed):
                s.__dict__[name] = Timed(getattr(s, name), name)
        return s

    def solve(stance, *args, **kwargs):
        calls.clear()
        c0 = time.process_time()
        out = real_solve(stance, *args, **kwargs)
        if calls:
            log.append((len(stance), round((time.process_time() - c0) * 1e3, 1),
                        out is not None, list(calls)))
        return out

    nlp.build_nlp, nlp.solve_candidate = build, solve
    _, env_name, com, vel = HAND_CASE
    env = load_environment(env_name)
    plan(env, com, vel, limb="auto")      # warm-up: the solvers built or loaded
    log.clear()
    c0 = time.process_time()
    p = plan(env, com, vel, limb="auto")
    total = (time.process_time() - c0) * 1e3
    for stance, ms, ok, solver_calls in log:
        print(f"stance of {stance}: {ms} ms, solved {ok}: {solver_calls}")
    print(f"total {total:.1f} ms CPU, limb {p.limb}, P {np.round(p.P, 4).tolist()}")


if __name__ == "__main__":
    main()
