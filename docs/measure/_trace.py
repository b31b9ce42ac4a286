# ruff: noqa  (shared by the measurement scripts whip_trace.py and diverge_trace.py)
"""Re-run one run with a callback at every 1 ms physics step of a time window.

:func:`traced_run` wraps the plant's ``step`` so that each control period whose start is
in ``[t0, t1]`` runs one physics step at a time, calls ``each(plant, v_before, obs)`` after
each, and then runs the recovery loop to its end and prints the outcome.
:func:`self_contacts`, :func:`environment_contacts` and :func:`fastest_and_jump` are what
both scripts print per step.
"""
import numpy as np

from pushrec_cosim.plant.pybullet_plant import pb
from pushrec_cosim.recovery.loop import run_recovery


def self_contacts(plant) -> dict[str, float]:
    """Link pair ("a/b", sorted) -> summed normal force of the VH's self-contacts, N."""
    pairs: dict[str, float] = {}
    for cp in pb.getContactPoints(bodyA=plant.body, bodyB=plant.body,
                                  physicsClientId=plant._cid):
        a, b = sorted((plant.link_names[cp[3]], plant.link_names[cp[4]]))
        # each self-contact is reported twice (A/B and B/A)
        pairs[f"{a}/{b}"] = pairs.get(f"{a}/{b}", 0.0) + cp[9] / 2
    return pairs


def environment_contacts(plant) -> dict[str, float]:
    """VH link -> summed normal force of its contacts with the environment, N."""
    env: dict[str, float] = {}
    for cp in pb.getContactPoints(bodyA=plant.body, physicsClientId=plant._cid):
        if cp[2] != plant.body:
            nm = plant.link_names[cp[3]]
            env[nm] = env.get(nm, 0.0) + cp[9]
    return env


def fastest_and_jump(v0: np.ndarray, v: np.ndarray) -> tuple[int, int, np.ndarray]:
    """(index of the fastest joint, index of the largest rate jump, the jumps), rad/s."""
    dv = v[6:] - v0[6:]
    return int(np.argmax(np.abs(v[6:]))), int(np.argmax(np.abs(dv))), dv


def traced_run(run, plant, t0: float, t1: float, each, on_error=None) -> None:
    """Run ``run`` on ``plant`` with ``each`` called per physics step in [t0, t1] (module doc).

    ``on_error(plant, v_before)`` is called when observing the plant fails (a divergence),
    before the error propagates.
    """
    step = plant.step

    def traced(tau, n):
        if not t0 - 1e-9 <= plant.observe().time_s <= t1:
            return step(tau, n)
        for _ in range(n):
            v0 = plant.observe().v
            step(tau, 1)
            try:
                o = plant.observe()
            except Exception:
                if on_error is not None:
                    on_error(plant, v0)
                raise
            each(plant, v0, o)

    plant.step = traced
    try:
        s = run_recovery(run, stop_early=True, plant=plant).summary
        print(s["outcome"], s["fall_reason"] or "")
    finally:
        plant.close()
