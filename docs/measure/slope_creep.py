# ruff: noqa  (a measurement script for docs/)
"""docs/robustness.md (Known gaps, timings sweep): does a loaded box creep on the 30° slope?

Run: python docs/measure/slope_creep.py

A foot-sized box (0.09 x 0.22 x 0.06 m, 1 kg, link friction 1.0) on a 30° slope of friction
0.8 (PyBullet multiplies them: 0.8 > tan 30° = 0.58), pressed by a vertical 300 N, 1 ms
steps: its slide along the slope from 0.5 to 2 s, with and without PyBullet's friction
anchors, at 20, 50 and 200 solver iterations.
"""
import math

import numpy as np
import pybullet as pb


def slide(anchor: bool, iterations: int, load_n: float = 300.0, t_s: float = 2.0) -> float:
    c = pb.connect(pb.DIRECT)
    pb.setGravity(0, 0, -9.81, physicsClientId=c)
    pb.setPhysicsEngineParameter(fixedTimeStep=0.001, numSolverIterations=iterations,
                                 physicsClientId=c)
    a = math.radians(30.0)
    q = pb.getQuaternionFromEuler([a, 0, 0])
    n = np.array([0.0, -math.sin(a), math.cos(a)])
    shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[2, 2, 0.05], physicsClientId=c)
    slope = pb.createMultiBody(0, shape, basePosition=[0, 0, -0.05], baseOrientation=q,
                               physicsClientId=c)
    pb.changeDynamics(slope, -1, lateralFriction=0.8, restitution=0.0, physicsClientId=c)
    shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[0.045, 0.11, 0.03],
                                    physicsClientId=c)
    box = pb.createMultiBody(1.0, shape, basePosition=(n * 0.0301).tolist(),
                             baseOrientation=q, physicsClientId=c)
    pb.changeDynamics(box, -1, lateralFriction=1.0, restitution=0.0, physicsClientId=c)
    if anchor:
        pb.changeDynamics(box, -1, frictionAnchor=1, physicsClientId=c)
    p0 = None
    for k in range(int(t_s / 0.001)):
        pos = pb.getBasePositionAndOrientation(box, physicsClientId=c)[0]
        pb.applyExternalForce(box, -1, [0, 0, -load_n], pos, pb.WORLD_FRAME, physicsClientId=c)
        pb.stepSimulation(physicsClientId=c)
        if k == 499:
            p0 = np.array(pb.getBasePositionAndOrientation(box, physicsClientId=c)[0])
    d = np.array(pb.getBasePositionAndOrientation(box, physicsClientId=c)[0]) - p0
    pb.disconnect(c)
    return float(np.linalg.norm(d - (d @ n) * n))


if __name__ == "__main__":
    for anchor in (False, True):
        for iterations in (20, 50, 200):
            print(f"friction anchors {anchor}, {iterations} iterations: slide 0.5-2 s "
                  f"{slide(anchor, iterations) * 1000:.3f} mm")
