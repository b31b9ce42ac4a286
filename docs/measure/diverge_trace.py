# ruff: noqa  (a measurement script for docs/)
"""docs/robustness.md (Session 8): re-run the one run of a single-run study file and print,
at every 1 ms physics step in [T0, T1] with a joint faster than THR rad/s (default 20), a
rate jump above 5 rad/s or a self-contact: the fastest joint, the largest jump, the VH's
self-contacts (N) and its contacts with the environment (N); at every control step the
clearance rows (arm link, body link, d mm), the rows the QP left violated (m/s^2, by its
slack), the QP's status, relaxation and joint-limit slacks, the largest torque and the
established contacts (CTRL), every non-adjacent link pair closer than 8 cm with d' (m/s;
< 0: approaching; NEAR), and the joints whose name starts with $ARM (default right_):
q, v, the commanded vdot and tau (ARM). On a divergence: the contacts and fastest joints
of the step that diverged (LAST).

Run: ARM=left_ PYTHONPATH=. python docs/measure/diverge_trace.py STUDY.toml T0 T1 [THR]
"""
import sys
import numpy as np
import pushrec_cosim.study  # noqa: F401
from pushrec_cosim.study import load_study
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.plant.factory import plant_for_run
from pushrec_cosim.plant.pybullet_plant import pb
from _trace import environment_contacts, fastest_and_jump, self_contacts, traced_run
from pushrec_cosim.wbc import clearance as C
from pushrec_cosim.wbc import controller as W

toml, t0, t1 = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
import os
ARM = os.environ.get('ARM', 'right_')
thr = float(sys.argv[4]) if len(sys.argv) > 4 else 20.0
run = next(iter(load_study(toml).runs()))
vh = build_vh()
names = vh.joint_names
plant = plant_for_run(run, vh)
orig_rows = C.ArmClearance.rows
orig_step = W.WholeBodyController.step
state = {}


def rows(self, q, v, dt):
    r = orig_rows(self, q, v, dt)
    state["rows"] = r
    return r


import pinocchio as pin
from pushrec_cosim.model.pinocchio_model import collision_geometry
ALL = {}


def near_pairs(model, q, v, lim=0.08):
    if not ALL:
        g = collision_geometry(model)
        objs = g.geometryObjects
        for i in range(len(objs)):
            for j in range(i + 1, len(objs)):
                ji, jj = objs[i].parentJoint, objs[j].parentJoint
                if model.parents[ji] == jj or model.parents[jj] == ji or ji == jj:
                    continue
                g.addCollisionPair(pin.CollisionPair(i, j))
        ALL.update(g=g, gd=pin.GeometryData(g), d=model.createData())
    g, gd, d = ALL["g"], ALL["gd"], ALL["d"]
    pin.forwardKinematics(model, d, q, v)
    pin.updateGeometryPlacements(model, d, g, gd)
    out = []
    for k, cp in enumerate(g.collisionPairs):
        r = pin.computeDistance(g, gd, k)
        if r.min_distance < lim:
            oa, ob = g.geometryObjects[cp.first], g.geometryObjects[cp.second]
            pa, pb_ = r.getNearestPoint1(), r.getNearestPoint2()
            def pv(o, p):
                vj = pin.getVelocity(model, d, o.parentJoint, pin.LOCAL_WORLD_ALIGNED)
                return vj.linear + np.cross(vj.angular, p - d.oMi[o.parentJoint].translation)
            rate = float(np.asarray(r.normal) @ (pv(ob, pb_) - pv(oa, pa)))
            out.append((oa.name[:-2], ob.name[:-2], round(r.min_distance * 1000, 1),
                        round(rate, 2)))
    return out


def cstep(self, time_s, q, v, *a, **k):
    out = orig_step(self, time_s, q, v, *a, **k)
    if t0 - 0.02 <= time_s <= t1:
        print("NEAR", f"{time_s:.3f}", near_pairs(self.clearance.model, q, v))
        arm = [i for i, n in enumerate(names) if n.startswith(ARM)]
        print("ARM", f"{time_s:.3f}", [(names[i].replace(ARM, ''), round(float(q[7 + i]), 2),
              round(float(v[6 + i]), 1), round(float(out.result.vdot[6 + i])), round(float(out.tau[i]), 1))
              for i in arm])
        r = state.get("rows")
        res = out.result
        pr = [] if r is None else [(a_, b_, round(d * 1000, 1)) for a_, b_, d in r.pairs]
        vd = np.asarray(res.vdot)
        viol = []
        if r is not None:
            g = r.J @ vd - r.a_min
            viol = [(p[0], p[1], round(float(x), 1)) for p, x in zip(r.pairs, g) if x < -1e-6]
        ja = np.argmax(np.abs(v[6:]))
        print(f"CTRL {time_s:.3f} status={res.status} relax={dict(res.relaxation)} "
              f"jlslack={ {names[i]: round(s, 1) for i, s in res.joint_limit_slack.items()} } "
              f"rows={pr} violated={viol} tau_max={names[int(np.argmax(np.abs(out.tau)))]}"
              f" {np.max(np.abs(out.tau)):.0f}  contacts={list(out.contacts)}")
    return out


def each(plant, v0, o):
    j, k, dv = fastest_and_jump(v0, o.v)
    big = {p: round(f) for p, f in self_contacts(plant).items() if f > 1.0}
    env = environment_contacts(plant)
    if abs(o.v[6 + j]) > thr or big or abs(dv[k]) > 5:
        print(f"{o.time_s:.3f} fastest {names[j]} {o.v[6 + j]:+.1f} jump {names[k]} "
              f"{dv[k]:+.1f} self {big} env { {p: round(f) for p, f in env.items()} }")


def on_error(plant, v0):
    for cp in pb.getContactPoints(bodyA=plant.body, physicsClientId=plant._cid):
        print("LAST contact", plant.link_names[cp[3]], cp[2] == plant.body and
              plant.link_names[cp[4]], round(cp[9]), "depth", round(cp[8] * 1000, 1))
    js = pb.getJointStates(plant.body, plant.joint_ids, physicsClientId=plant._cid)
    vv = np.array([x[1] for x in js])
    top = np.argsort(-np.abs(vv))[:5]
    print("LAST v", [(names[i], round(vv[i], 1), round(vv[i] - v0[6 + i], 1)) for i in top])


C.ArmClearance.rows = rows
W.WholeBodyController.step = cstep
traced_run(run, plant, t0, t1, each, on_error)
