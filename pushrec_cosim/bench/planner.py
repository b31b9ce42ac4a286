"""Benchmark of the simple-model planner on the paper's three cases (Tables III-V).

``run(repeats)`` returns one object per figure: ``{name, median_s, p90_s, n, ...}`` for the
fall indicator, the support change (step phase + P search), the two static regions the plan
records and the total, per case; and one case with a hand candidate added
(:data:`HAND_CASE`: env3, a push towards the wall, ``limb = "auto"``), whose total is the
wall time of the whole ``plan()`` call (every candidate: both feet and the hand) and whose
parts are the chosen plan's. The
first call of each case (CasADi builds its solvers, or loads the compiled SQP of
the on-disk cache: :mod:`pushrec_cosim.simple_model.nlp_cache`) is a warm-up, not timed.
"""

from __future__ import annotations

import numpy as np

#: The paper studies whose published state after the push is the planner's input.
PAPER_TABLES = ("table3", "table4", "table5")
#: The case with a hand candidate: (name, environment, COM at t_BR (m), COM velocity (m/s)),
#: a push to the right towards env3's wall (docs/planner.md: the right hand is chosen).
HAND_CASE = ("env3_hand", "env3", (0.02, 0.06, 0.86), (0.9, 0.0, 0.0))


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


#: Median targets of the totals, s: a paper case; the case with a hand candidate (issue 18).
TARGET_TOTAL_S = 0.010
TARGET_HAND_TOTAL_S = 0.015


def run(repeats: int = 20) -> list[dict]:
    """Time the planner's operations on Tables III-V and :data:`HAND_CASE`.

    ``repeats`` samples per figure.
    """
    from pushrec_cosim.config.settings import AUTO_LIMB

    out = []
    for name, env_name, com, vel, published in paper_cases():
        out += _case(name, env_name, com, vel, repeats, published=published)
    name, env_name, com, vel = HAND_CASE
    out += _case(name, env_name, com, vel, repeats, limb=AUTO_LIMB)
    return out


def _case(name: str, env_name: str, com, vel, repeats: int, limb: str | None = None,
          published: np.ndarray | None = None) -> list[dict]:
    """The rows of one case; with ``limb`` the total is the whole call's wall time."""
    import time

    from pushrec_cosim.config import defaults as D
    from pushrec_cosim.model.environment import load_environment
    from pushrec_cosim.simple_model.api import plan

    env = load_environment(env_name)
    chosen = limb if limb is not None else D.LIMB
    first = plan(env, com, vel, limb=chosen)  # warm-up (solver build)
    samples: dict[str, list[float]] = {"fall_indicator_s": [], "support_change_s": [],
                                       "static_regions_s": [], "total_s": []}
    for _ in range(repeats):
        t0 = time.perf_counter()
        p = plan(env, com, vel, limb=chosen)
        wall = time.perf_counter() - t0
        for k in samples:
            samples[k].append(wall if limb is not None and k == "total_s" else p.timings[k])
    extra: dict = {"P": None if first.P is None else first.P.tolist()}
    if published is not None:
        extra["distance_to_published_P_m"] = (None if first.P is None else
                                              float(np.linalg.norm(first.P - published)))
    if limb is not None:
        choice = first.limb_choice or {}
        extra.update(limb=first.limb, candidates=len(choice.get("candidates") or []))
    target = TARGET_TOTAL_S if limb is None else TARGET_HAND_TOTAL_S
    rows = []
    for k, v in samples.items():
        a = np.array(v)
        rows.append({"name": f"planner.{name}.{k.removesuffix('_s')}",
                     "median_s": float(np.median(a)), "p90_s": float(np.quantile(a, 0.9)),
                     "n": len(a), "target_s": target if k == "total_s" else None, **extra})
    return rows
