# ruff: noqa  (a measurement script for docs/)
"""docs/performance.md: the arm-body clearance's own cost per control step, on the states
the controller saw in one Table III run (any tree: it times ``ArmClearance.rows`` only).

Records the (q, v) of every call of ``rows`` during one in-process run, then times
``rows`` on them with a fresh ``ArmClearance`` (the best of R passes), and counts the steps
with a row, the rows and the pairs whose bounding spheres pass (the exact distances
computed). Also writes the rows' digest so two trees can be compared to the bit.

Run: PYTHONPATH=. python docs/measure/clearance_rows.py [STUDY] [R]  (default Table III, 5)
"""
import hashlib, sys, time
import numpy as np
import pinocchio as pin
import pushrec_cosim.study  # noqa: F401  (import order)
from pushrec_cosim.model.pinocchio_model import collision_geometry, load_pinocchio
from pushrec_cosim.model.vh import build_vh
from pushrec_cosim.recovery.loop import run_recovery
from pushrec_cosim.study import load_study
from pushrec_cosim.wbc import clearance as C

study = sys.argv[1] if len(sys.argv) > 1 else "studies/paper/table3.toml"
repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 5
states, real = [], C.ArmClearance.rows


def recording(self, q, v, dt):
    states.append((np.array(q, float), np.array(v, float), dt))
    return real(self, q, v, dt)


C.ArmClearance.rows = recording
run_recovery(load_study(study).base_run())
C.ArmClearance.rows = real

vh = build_vh()
model, _ = load_pinocchio(vh)
geometry = collision_geometry(model, vh)
best = np.inf
for _ in range(repeats):
    clear = C.ArmClearance(model, geometry)
    t0 = time.perf_counter()
    out = [clear.rows(q, v, dt) for q, v, dt in states]
    best = min(best, time.perf_counter() - t0)
digest = hashlib.sha256()
for r in out:
    if r is not None:
        digest.update(r.J.tobytes() + r.a_min.tobytes() + repr(r.pairs).encode())
clear = C.ArmClearance(model, geometry)   # the spheres' passes (the exact distances)
passes = 0
for q, _, _ in states:
    pin.forwardKinematics(model, clear.data, q)
    pin.updateGeometryPlacements(model, clear.data, clear.geometry, clear.geometry_data)
    centre = [clear.geometry_data.oMg[i].translation for i in range(len(clear._radius))]
    passes += sum(np.linalg.norm(centre[p.first] - centre[p.second]) - clear._radius[p.first]
                  - clear._radius[p.second] < clear.params.influence_m
                  for p in clear.geometry.collisionPairs)
n = len(states)
print(f"{n} control steps: rows() {best / n * 1e6:.1f} us per step, {best * 1e3:.1f} ms per run "
      f"(best of {repeats}); steps with a row {sum(r is not None for r in out)}, rows "
      f"{sum(len(r.a_min) for r in out if r is not None)}, sphere passes {passes} "
      f"({passes / n:.2f} per step of {len(clear.geometry.collisionPairs)} pairs); "
      f"rows digest {digest.hexdigest()[:16]}")
