"""Benchmark of the simple-model planner on the paper's three cases (Tables III-V).

``run(repeats)`` returns one object per figure: ``{name, median_s, p90_s, n, ...}`` for the
fall indicator, the support change (step phase + P search), the two static regions the plan
records and the total, per case. The
first call of each case (CasADi builds its solvers, or loads the compiled SQP of
the on-disk cache: :mod:`pushrec_cosim.simple_model.nlp_cache`) is a warm-up, not timed.
"""

from __future__ import annotations

import numpy as np

#: The paper studies whose published state after the push is the planner's input.
PAPER_TABLES = ("table3", "table4", "table5")


def paper_cases() -> list[tuple]:
    """The paper cases, one tuple per table, read from ``studies/paper/<name>.toml``.

    Each is ``(name, environment, COM at t_BR (m), COM velocity (m/s), published P (m))``;
    the published values live only in the study's ``[reference]``.
    """
    from pushrec_cosim.commands.check import PAPER_DIR
    from pushrec_cosim.study import load_study

    out = []
    for name in PAPER_TABLES:
        study = load_study(PAPER_DIR / f"{name}.toml")
        ref = study.reference
        out.append((name, study.base_run().scenario.environment,
                    tuple(ref["com_after_push"]["value"]),
                    tuple(ref["com_vel_after_push"]["value"]), np.asarray(ref["P"]["value"])))
    return out


def run(repeats: int = 20) -> list[dict]:
    """Time the planner's operations on Tables III-V, ``repeats`` samples per figure."""
    from pushrec_cosim.model.environment import load_environment
    from pushrec_cosim.simple_model.api import plan

    out = []
    for name, env_name, com, vel, published in paper_cases():
        env = load_environment(env_name)
        first = plan(env, com, vel)  # warm-up (solver build)
        samples: dict[str, list[float]] = {"fall_indicator_s": [], "support_change_s": [],
                                           "static_regions_s": [], "total_s": []}
        for _ in range(repeats):
            p = plan(env, com, vel)
            for k in samples:
                samples[k].append(p.timings[k])
        dist = None if first.P is None else float(np.linalg.norm(first.P - published))
        for k, v in samples.items():
            a = np.array(v)
            out.append({"name": f"planner.{name}.{k.removesuffix('_s')}",
                        "median_s": float(np.median(a)), "p90_s": float(np.quantile(a, 0.9)),
                        "n": len(a), "target_s": 0.010 if k == "total_s" else None,
                        "P": None if first.P is None else first.P.tolist(),
                        "distance_to_published_P_m": dist})
    return out
