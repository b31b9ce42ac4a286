"""How close two of the VH's links can come within the joint limits (sampled).

The relative pose of two links depends only on the joints on the chain between them:
those joints are set to every corner of their limit box and to ``n_random`` uniform
samples inside it (the others at zero), and the smallest distance between the two
collision shapes over all of them, refined by a local search (Powell, within the limits) from the
``n_refine`` closest samples, is returned (PyBullet's ``getClosestPoints``).
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy.optimize import minimize

from pushrec_cosim.plant.pybullet_plant import pb


def chain_joints(plant, a: int, z: int) -> list[int]:
    """Joint (= child link) indices on the kinematic chain between links ``a`` and ``z``."""
    c, b = plant._cid, plant.body

    def up(link: int) -> list[int]:
        out = [link]
        while link >= 0:
            link = pb.getJointInfo(b, link, physicsClientId=c)[16]
            out.append(link)
        return out

    ua, uz = up(a), up(z)
    common = next(x for x in ua if x in uz)
    path = ua[:ua.index(common)] + uz[:uz.index(common)]
    return [j for j in path if j >= 0 and pb.getJointInfo(b, j, physicsClientId=c)[2]
            == pb.JOINT_REVOLUTE]


def min_distance_within_limits(plant, a: int, z: int, n_random: int, seed: int = 0,
                               max_distance_m: float = 0.5, n_refine: int = 5) -> float:
    """Smallest distance (m) between links ``a`` and ``z`` over the sampled joint values."""
    c, b = plant._cid, plant.body
    joints = chain_joints(plant, a, z)
    lo = np.array([pb.getJointInfo(b, j, physicsClientId=c)[8] for j in joints])
    hi = np.array([pb.getJointInfo(b, j, physicsClientId=c)[9] for j in joints])
    for j in plant.joint_ids:
        pb.resetJointState(b, j, 0.0, 0.0, physicsClientId=c)
    rng = np.random.default_rng(seed)
    corners = (np.where(np.array(m), hi, lo)
               for m in itertools.product((False, True), repeat=len(joints)))
    samples = itertools.chain(corners, (lo + rng.random(lo.size) * (hi - lo)
                                        for _ in range(n_random)))

    def distance(x: np.ndarray) -> float:
        for j, xj in zip(joints, np.clip(x, lo, hi), strict=True):
            pb.resetJointState(b, j, float(xj), 0.0, physicsClientId=c)
        return min((cp[8] for cp in pb.getClosestPoints(
            b, b, max_distance_m, linkIndexA=a, linkIndexB=z, physicsClientId=c)),
            default=max_distance_m)

    found = sorted((distance(x), tuple(x)) for x in samples)
    # then a local search from the closest few: the minimum is often inside the box
    best = found[0][0]
    for d0, x0 in found[:n_refine]:
        res = minimize(distance, np.array(x0), method="Powell",
                       bounds=list(zip(lo, hi, strict=True)), options={"xtol": 1e-4})
        best = min(best, d0, float(res.fun))
    plant.reset()
    return float(best)
