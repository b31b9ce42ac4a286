# ruff: noqa  (a measurement script for docs/)
"""Measurement (docs/): the static region with the exact contact wrench cone (default) and
with the former default, the torsion bound at alpha = 0.6 m, on the planner's own Table
III step (the new sole on the slope, the right sole on the ground) and on the seeded
contact sets of tests/simple_model/test_static_region.py (slope soles, near-vertical hands):
area ratio and how far the old region reaches outside the exact one; then the planner's P
on the published states with either model."""
import dataclasses, sys
import numpy as np
sys.path.insert(0, "tests")
from pushrec_cosim.geometry.polygon import halfplanes_of_polygon, signed_area
from pushrec_cosim.simple_model.api import plan
from pushrec_cosim.simple_model.static_region import solve_static_region
import simple_model.test_static_region as T


def compare(label, contacts):
    exact = solve_static_region(contacts, 79.0)
    old = solve_static_region([dataclasses.replace(c, model="torsion", alpha=0.6)
                               for c in contacts], 79.0)
    a, b = halfplanes_of_polygon(exact.vertices)
    out = max(float(np.max(a @ v - b)) for v in old.vertices)
    print(f"{label:<40} exact {signed_area(exact.vertices):.4f} m^2, alpha=0.6 "
          f"{signed_area(old.vertices):.4f} m^2, ratio {signed_area(old.vertices) / signed_area(exact.vertices):.2f}, "
          f"old vertex up to {out:.3f} m outside the exact region")


p = plan("env2", (0.0, 0.11, 0.86), (0.01, 0.83, 0.0))
stance = [c for c in p.contacts if c.name in p.stance]
compare("Table III after the step", [*stance, p.new_contact])
for i, kinds in enumerate(T.CASES):
    rng = np.random.default_rng(1234 + i)
    compare("+".join(kinds), T._random_contacts(rng, kinds))
