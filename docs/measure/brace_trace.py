# ruff: noqa  (a measurement script for docs/: import order matters on this tree)
"""docs/planner.md (Session 10): a hand run's trace with and without the muscles.

usage: MUSCLE=50|0 [T1=0.6] [JOINTS=a,b,...] [EXEMPT=s1,s2] PYTHONPATH=.
       python docs/measure/brace_trace.py
       [MAGNITUDE_N] [ENVIRONMENT]   (default: studies/hands/wall_push.toml's base run, env3,
       50 N s; MUSCLE is plant.muscle_max_speed, rad/s, 0: off)

Prints the outcome, then per control period up to T1: the head, thorax and pelvis link
positions (x towards the wall), the palm and its velocity, the COM velocity, the contacts
the controller holds, the environment contacts (N) and the joints the plant's Hill curve
clipped beyond the command (command, mean clip over the period, rate); the clip summed over
the run (N m s); then per period the JOINTS' q, v, commanded torque / effort and what the
QP's Hill bound at the period's start rate takes off the effort ("lost", N m, computed at
50 rad/s even with MUSCLE=0). EXEMPT: the joints whose name contains one of these strings
keep their full effort in the plant and in the QP (a diagnostic: which joints' Hill curve
decides the outcome).
"""
import os, sys, json, tomllib
import numpy as np
import pinocchio as pin
from pathlib import Path
import pushrec_cosim.plant.pybullet_plant as pp
from pushrec_cosim.plant.pybullet_plant import pb
import pushrec_cosim.wbc.controller as wc
from pushrec_cosim.recovery import run_recovery
from pushrec_cosim.study import parse_study
from pushrec_cosim.model.muscle import torque_bounds

STUDY = Path("studies/hands/wall_push.toml")   # its base run, other push / environment
data = tomllib.loads(STUDY.read_text()); data.pop("design", None)
mag = float(sys.argv[1]) if len(sys.argv) > 1 else 500.0
data["scenario"]["push"]["magnitude"] = mag
if len(sys.argv) > 2: data["scenario"]["environment"] = sys.argv[2]
data.setdefault("plant", {})["muscle_max_speed"] = float(os.environ.get("MUSCLE", "50"))
run = parse_study(data, file=str(STUDY), study_dir=STUDY.parent).runs()[0]
print("muscle", run.plant.muscle_max_speed)
from pushrec_cosim.model.vh import build_vh
import pushrec_cosim.wbc.qp.formulate as F

_names = build_vh().joint_names
_pats = [p for p in os.environ.get("EXEMPT", "").split(",") if p]
_ex = np.array([any(p in n for p in _pats) for n in _names])
if _ex.any():
    print("exempt", [n for n, e in zip(_names, _ex) if e])
    _tb = F.torque_bounds

    def _bounds(effort, v, w0, k):
        lo, hi = _tb(effort, v, w0, k)
        e = np.asarray(effort, float)
        return np.where(_ex, -e, lo), np.where(_ex, e, hi)

    F.torque_bounds = _bounds
    _mw = pp.PyBulletPlant._muscle_watch
    pp.PyBulletPlant._muscle_watch = lambda self, tau: [(i, o) for i, o in _mw(self, tau)
                                                        if not _ex[i]]
rec = []
cur = {}
class P(pp.PyBulletPlant):
    def step(self, tau, n_steps=1):
        tau = np.asarray(tau, float)
        deficit = np.zeros_like(tau)
        orig = self._deliverable
        def deliv(t, watch):
            out = orig(t, watch)
            deficit[:] += np.abs(np.asarray(t) - np.asarray(out))
            return out
        self._deliverable = deliv
        try:
            super().step(tau, n_steps)
        finally:
            del self._deliverable
        cur["deficit"] = deficit / n_steps
        rec.append(dict(cur)); cur.clear()
    def observe(self):
        o = super().observe()
        if "t" not in cur:
            cur["t"] = o.time_s
            env = {}
            for cp in pb.getContactPoints(bodyA=self.body, physicsClientId=self._cid):
                if cp[2] != self.body:
                    nm = self.link_names[cp[3]]; env[nm] = env.get(nm, 0.0) + cp[9]
            cur["env"] = env
            pos = {}
            for nm in ("head", "right_hand", "thorax", "right_upper_arm", "pelvis"):
                if nm in self.link_index:
                    i = self.link_index[nm]
                    c = self._cid
                    pos[nm] = (pb.getBasePositionAndOrientation(self.body, physicsClientId=c)[0]
                               if i < 0 else pb.getLinkState(self.body, i, physicsClientId=c)[0])
            cur["pos"] = pos
        return o
pp.PyBulletPlant = P
_step = wc.WholeBodyController.step
names = None
def step(self, t, q, v, in_contact):
    global names
    out = _step(self, t, q, v, in_contact)
    lim = self.limits
    lo, hi = torque_bounds(lim.tau_max, v[6:], lim.muscle_max_speed, lim.muscle_curvature) \
        if lim.muscle_max_speed > 0 else (-lim.tau_max, lim.tau_max)
    fs = out.terms.frames.get("right_palm")
    cur.update(tc=float(t), tau=np.asarray(out.tau).copy(), v=v[6:].copy(), q=q.copy(),
               vdot=np.asarray(out.result.vdot)[6:].copy(), tmax=np.asarray(lim.tau_max),
               palm=None if fs is None else fs.position_world.copy(),
               palmv=None if fs is None else fs.twist_world[:3].copy(),
               com=out.terms.com_world.copy(), comv=out.terms.com_velocity_world.copy(),
               contacts=out.contacts, relaxed=out.relaxed,
               track=out.tracking)
    return out
wc.WholeBodyController.step = step
res = run_recovery(run)
s = res.summary
print({k: s.get(k) for k in ("recovered", "fall_reason", "limb", "P", "t_BR", "time_to_stop_s")})
from pushrec_cosim.model.vh import build_vh
names = build_vh().joint_names
T1 = float(os.environ.get("T1", "0.6"))
tot = {}
for r in rec:
    if "tau" not in r or r["tc"] > T1: continue
    d = r["deficit"]; tau = r["tau"]
    top = np.argsort(-d)[:4]
    clip = [(names[i], round(float(tau[i]), 1), round(float(d[i]), 1),
             round(float(r["v"][i]), 1)) for i in top if d[i] > 0.5]
    for i in range(len(d)): tot[names[i]] = tot.get(names[i], 0.0) + d[i] * 0.01
    th = pin.Quaternion(r["q"][6], r["q"][3], r["q"][4], r["q"][5]).toRotationMatrix()
    pos = r["pos"]
    env = {k: round(v_) for k, v_ in r["env"].items() if v_ > 1}
    palm = r["palm"]
    pl = None if palm is None else np.round(palm, 3).tolist()
    pv = None if palm is None else np.round(r['palmv'], 2).tolist()
    print(f"{r['tc']:.2f} head x {pos['head'][0]:.3f} z {pos['head'][2]:.2f} "
          f"thx {pos['thorax'][0]:.3f} pelv x {pos['pelvis'][0]:.3f} palm {pl} pv {pv} "
          f"comv {np.round(r['comv'], 2).tolist()} ct {r['contacts']} rel {int(r['relaxed'])} "
          f"env {env} clip {clip}")
print("clip impulse N m s (0-T1):",
      sorted(((round(v_, 2), k) for k, v_ in tot.items() if v_ > 0.01), reverse=True)[:12])
J = os.environ.get("JOINTS", "lumbar_lateral_bending,thoracic_lateral_bending,"
                   "neck_lateral_bending,right_clavicle_elevation,right_shoulder_abduction,"
                   "right_elbow,right_hip_adduction,left_hip_adduction").split(",")
idx = [names.index(j) for j in J]
print("cols per joint: q v tau [lo hi] ; lost = effort - bound in tau's direction")
for r in rec:
    if "tau" not in r or r["tc"] > T1 or r["tc"] < 0.08: continue
    lim_lo, lim_hi = torque_bounds(r["tmax"], r["v"], 50.0, 0.25)
    parts = []
    for i in idx:
        tau = r["tau"][i]; b = lim_hi[i] if tau > 0 else lim_lo[i]
        parts.append(f"{J[idx.index(i)][:14]} {r['q'][7+i]:+.2f} {r['v'][i]:+.1f} "
                     f"{tau:+.0f}/{r['tmax'][i]:.0f} lost{r['tmax'][i]-abs(b):.0f}")
    print(f"{r['tc']:.2f} " + " | ".join(parts))
