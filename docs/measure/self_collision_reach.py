# ruff: noqa  (a measurement script for docs/)
"""docs/model.md, docs/performance.md: which self-collision pairs can meet, what they cost.

usage: PYTHONPATH=. python docs/measure/self_collision_reach.py reach [N_RANDOM] [PAIR...]
           per non-adjacent pair (or per PAIR given as link_a/link_b) of shaped links, the smallest distance between their
           collision shapes within the joint limits: every corner of the limits of the
           joints on the chain between the two links, N_RANDOM (default 2000) uniform
           samples inside, and a local search (Powell, within the limits) from the 5
           closest; the other joints at zero (they do not move one link against the other)
       PYTHONPATH=. python docs/measure/self_collision_reach.py cost [REPEATS]
           the CPU time of stepSimulation in Table III in process, interleaved: the
           shipped plant (adjacent pairs off), the pairs that cannot meet off too, the
           pairs whose boxes overlap in most steps off too (this changes the motion), and
           self-collision off
"""
import itertools, sys, time

import numpy as np
from scipy.optimize import minimize

import pushrec_cosim.plant.pybullet_plant as mod
from pushrec_cosim.model.environment import load_environment
from pushrec_cosim.plant.pybullet_plant import PyBulletPlant, pb

#: found by `reach`: > 50 mm apart at the closest
UNREACHABLE = (("abdomen", "head"), ("pelvis", "head"), ("left_thigh", "left_sole"),
               ("right_thigh", "right_sole"))
#: the pairs whose bounding boxes overlap in most control periods of Table III
OVERLAPPING = (("head", "right_upper_arm"), ("left_upper_arm", "head"),
               ("left_thigh", "abdomen"), ("abdomen", "right_thigh"), ("pelvis", "thorax"))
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


def reach(n_random=2000, names=()):
    with PyBulletPlant(load_environment("env1")) as p:
        if names:
            p.self_collision_pairs = [tuple(p.link_index[x] for x in n.split("/"))
                                      for n in names]
        for a, z in p.self_collision_pairs:   # one line per pair, as it is found
            d = min_distance_within_limits(p, a, z, n_random)
            print(f"{p.link_names[a]:>16s} / {p.link_names[z]:<16s} {1e3 * d:8.1f} mm",
                  flush=True)


def cost(repeats=5):
    from pushrec_cosim.recovery import run_recovery
    from pushrec_cosim.study import load_study

    spent = [0.0]
    step = pb.stepSimulation

    def timed(**k):
        t = time.process_time()
        step(**k)
        spent[0] += time.process_time() - t

    pb.stepSimulation = timed
    off_pairs = {"shipped (adjacent pairs off)": (True, ()),
                 "the pairs that cannot meet off too": (True, UNREACHABLE),
                 "the overlapping pairs off too (other motion)": (True, UNREACHABLE + OVERLAPPING),
                 "self-collision off (other motion)": (False, ())}

    class Plant(PyBulletPlant):
        setting = (True, ())

        def __init__(self, *a, **k):
            k["self_collision"] = Plant.setting[0]
            super().__init__(*a, **k)
            for x, y in Plant.setting[1]:
                pb.setCollisionFilterPair(self.body, self.body, self.link_index[x],
                                          self.link_index[y], 0, physicsClientId=self._cid)

    mod.PyBulletPlant = Plant   # the plant factory builds this class
    run = load_study("studies/paper/table3.toml").base_run()
    out = {k: [] for k in off_pairs}
    for rep in range(repeats + 1):   # the first round warms up
        for name, setting in off_pairs.items():
            Plant.setting = setting
            spent[0] = 0.0
            run_recovery(run)
            if rep:
                out[name].append(spent[0])
    for name, v in out.items():
        print(f"{name:46s} stepSimulation CPU median {np.median(v):.3f} s "
              f"({', '.join(f'{x:.3f}' for x in v)})")


if __name__ == "__main__":
    what = sys.argv[1] if len(sys.argv) > 1 else "reach"
    arg = int(sys.argv[2]) if len(sys.argv) > 2 else None
    reach(arg or 2000, sys.argv[3:]) if what == "reach" else cost(arg or 5)
