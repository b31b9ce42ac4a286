# ruff: noqa  (a measurement script for docs/)
"""docs/robustness.md (Session 10): why the stepping sole slides down the 30° slope.

Run: PYTHONPATH=. python docs/measure/slide_trace.py STUDY_TOML INDEX T0 T1
     [link_friction=0.5] [plant.solver_iterations=N ...]
     (link_friction: every VH link's friction set to this after the plant is built, 0.5 is
     what main 561cf63's plant had; other settings: dotted keys of the run)

Re-runs run INDEX of STUDY_TOML and records, at every 1 ms physics step in [T0, T1], the
stepping sole's contact points with the environment (link, position, normal force, the two
lateral friction forces and their directions), the sole link's velocity, and at every
control step what the controller used (established contacts, relaxed QP, flags). Prints a
summary per 0.1 s: points, their normal sum, the summed tangential force / normal in the
slope's frame, the largest per-point ratio, the sole's slip speed along the slope, the COP
against the sole's edges.
"""
import sys

import numpy as np

import pushrec_cosim.study  # noqa: F401  (import order)
from pushrec_cosim.study import load_study
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.plant.factory import plant_for_run
from pushrec_cosim.plant.pybullet_plant import pb
from pushrec_cosim.recovery.loop import run_recovery
from pushrec_cosim.wbc import controller as wc

study, index, t0, t1 = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
out = None
extra = [a for a in sys.argv[5:] if "=" in a and not a.startswith("link_friction=")]
link_friction = [float(a.split("=")[1]) for a in sys.argv[5:] if a.startswith("link_friction=")]
run = list(load_study(study).runs())[index]
if extra:
    upd: dict = {}
    for a in extra:
        k, v = a.split("=")
        upd[k] = float(v) if "." in v else int(v)
    sect = {}
    for k, v in upd.items():
        s, f = k.split(".", 1)
        sect.setdefault(s, {})[f] = v
    run = run.model_copy(update={s: getattr(run, s).model_copy(update=f)
                                 for s, f in sect.items()})
print(run.method.reflex_time, run.method.step_time, run.method.post_step_time,
      run.plant.solver_iterations)
vh = build_vh()
plant = plant_for_run(run, vh)
for li in plant.link_names if link_friction else ():
    pb.changeDynamics(plant.body, li, lateralFriction=link_friction[0],
                      physicsClientId=plant._cid)
print("VH link friction", {pb.getDynamicsInfo(plant.body, li, physicsClientId=plant._cid)[1]
                           for li in plant.link_names})
n_slope = np.array([0.0, -0.5, np.sqrt(3) / 2])
rec = []       # per physics step
ctl = []       # per control step

step0 = wc.WholeBodyController.step


def cstep(self, time_s, q, v, in_contact):
    o = step0(self, time_s, q, v, in_contact)
    r = o.result
    ctl.append((time_s, tuple(sorted(o.contacts)), o.relaxed, dict(r.relaxation),
                dict(in_contact), self._landed))
    return o


wc.WholeBodyController.step = cstep
limb = None
step = plant.step


def record():
    t = plant.observe().time_s
    c, b = plant._cid, plant.body
    pts = []
    for env in plant._env_bodies:
        for cp in pb.getContactPoints(b, env, physicsClientId=c):
            lb = plant._limb_of.get(cp[3])
            if lb is None or "foot" not in lb:
                continue
            pts.append((lb, cp[3], env, *cp[6], cp[8], cp[9], cp[10], *cp[11], cp[12],
                        *cp[13], *cp[7]))
    vel = {}
    for lb, li in plant.sole_links.items():
        st = pb.getLinkState(b, li, computeLinkVelocity=1, physicsClientId=c)
        vel[lb] = (np.array(st[4]), np.array(st[5]), np.array(st[6]), np.array(st[7]),
                   np.array(st[0]))
    rec.append((t, pts, vel))


def traced(tau, n):
    if not t0 - 1e-9 <= plant.observe().time_s <= t1:
        return step(tau, n)
    for _ in range(n):
        step(tau, 1)
        record()


plant.step = traced
try:
    s = run_recovery(run, stop_early=False, plant=plant).summary
    print("outcome:", s["outcome"], s["fall_reason"] or "")
finally:
    half = None
    try:
        li = plant.sole_links["right_foot"]
        half = pb.getCollisionShapeData(plant.body, li, physicsClientId=plant._cid)
    except Exception:
        pass
    plant.close()
print("sole collision shapes", half)

# summary per 0.1 s
import collections
for lb in ("left_foot", "right_foot"):
    print(f"== {lb}")
    bins = collections.defaultdict(list)
    for t, pts, vel in rec:
        bins[int(t * 10 + 1e-9)].append((t, [p for p in pts if p[0] == lb], vel[lb]))
    for k in sorted(bins):
        rows = bins[k]
        npts, fn_sum, ratio, pmax, slip, ztilt, envs, ptslip = [], [], [], [], [], [], set(), []
        for t, pts, (p, orn, lv, av, com) in rows:
            F = np.zeros(3)
            fnt = 0.0
            rmax = 0.0
            for p_ in pts:
                (_, li, env, px, py, pz, dist, fn, f1, d1x, d1y, d1z, f2, d2x, d2y, d2z,
                 nx, ny, nz) = p_
                f = fn * np.array([nx, ny, nz]) + f1 * np.array([d1x, d1y, d1z]) + \
                    f2 * np.array([d2x, d2y, d2z])
                F += f
                fnt += fn
                envs.add(env)
                if fn > 1.0:
                    rmax = max(rmax, np.hypot(f1, f2) / fn)
                    r = np.array([px, py, pz]) - com
                    vp = lv + np.cross(av, r)
                    ptslip.append(np.linalg.norm(vp - (vp @ n_slope) * n_slope))
            npts.append(len(pts))
            # the surface's frame: the contact normal the points report (the slope's or z)
            n = (np.array(pts[0][-3:]) if pts else n_slope)
            fn_sum.append(F @ n if pts else 0.0)
            ft = F - (F @ n) * n
            ratio.append(np.linalg.norm(ft) / max(F @ n, 1e-9) if pts else np.nan)
            pmax.append(rmax)
            up = np.array([0.0, np.sqrt(3) / 2, 0.5]) if (pts and pts[0][-1] < 0.99) \
                else np.array([0.0, 1.0, 0.0])
            slip.append(lv @ up)  # + up the surface (forward on the ground)
        c = [x for x in ctl if k / 10 - 1e-9 <= x[0] < (k + 1) / 10 - 1e-9]
        est = sum(lb in x[1] for x in c)
        rel = sum(x[2] for x in c)
        relk = collections.Counter(kk for x in c for kk in x[3])
        print(f"{k/10:.1f}s pts {min(npts)}-{max(npts)} Fn {np.mean(fn_sum):6.0f} "
              f"Ft/Fn {np.nanmean(ratio):.2f} (max {np.nanmax(ratio) if np.any(np.isfinite(ratio)) else np.nan:.2f}) "
              f"pt max {max(pmax):.2f} v-fwd {np.mean(slip)*1000:+6.1f} mm/s "
              f"pt slip {np.mean(ptslip)*1000 if ptslip else 0:5.1f} mm/s envs {sorted(envs)} "
              f"est {est}/{len(c)} relaxed {rel} {dict(relk)}")
