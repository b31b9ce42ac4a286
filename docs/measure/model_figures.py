# ruff: noqa  (a measurement script for docs/: import order matters on this tree)
"""Figures of docs/model.md: the standing COM height with de Leva's own mass fractions
(trunk factor 1) and with the shipped trunk factor, and the trunk mass moved.
Run: PYTHONPATH=. python docs/measure/model_figures.py  (reads model/ internals: a
measurement script for the docs, written against the tree of its commit)."""
import pushrec_cosim.study  # noqa: F401  (import order)
from pushrec_cosim.model import anthropometry as anth
from pushrec_cosim.model import urdf_builder as ub
from pushrec_cosim.model.vh import build_vh

bodies = ub._bodies()
by_name = {b.name: b for b in bodies}
aux = []
for b in bodies:
    names = [f"{j.name}_link" for j in b.chain[:-1]] + ([b.name] if b.segment is None else [])
    aux += [(n, ub._aux_owner(b), b.centre_world) for n in names]
extra = sum(ub.AUX_MASS_KG * (pos[2] - by_name[o].com_world[2]) for _, o, pos in aux)
heights = {b.segment: float(b.com_world[2]) for b in bodies if b.segment}


def com_height(f: float) -> float:
    fr = anth.mass_fractions(f)
    w = {k: fr[k] * (2.0 if k in anth.BILATERAL else 1.0) for k in fr}
    return sum(w[k] * heights[k] for k in w) + extra / anth.VH_MASS_KG


def trunk_kg(f: float) -> float:
    fr = anth.mass_fractions(f)
    return anth.VH_MASS_KG * sum(fr[k] for k in anth.TRUNK)


vh = build_vh()
f = vh.trunk_mass_factor
print(f"trunk factor {f:.3f}")
print(f"standing COM height, de Leva fractions: {com_height(1.0):.3f} m; shipped: {com_height(f):.3f} m")
print(f"trunk mass {trunk_kg(1.0):.1f} -> {trunk_kg(f):.1f} kg "
      f"({100 * trunk_kg(1.0) / anth.VH_MASS_KG:.1f} % -> {100 * trunk_kg(f) / anth.VH_MASS_KG:.1f} %)")

# the quiet stance: lean angle and COM (Pinocchio) at the default COM offset
import math  # noqa: E402

import pinocchio as pin  # noqa: E402

from pushrec_cosim.model.pinocchio_model import load_pinocchio  # noqa: E402
from pushrec_cosim.model.posture import (  # noqa: E402
    QUIET_STANCE_COM_AHEAD_M,
    initial_configuration,
    quiet_stance_lean_rad,
)

model, data = load_pinocchio(vh)
print(f"quiet stance: lean {math.degrees(quiet_stance_lean_rad(vh)):.2f} deg for the COM "
      f"{QUIET_STANCE_COM_AHEAD_M:.3f} m ahead of the ankles")
for posture in ("upright", "standing"):
    com = pin.centerOfMass(model, data, initial_configuration(vh, posture))
    print(f"{posture}: COM (x, y, z) = ({com[0]:.4f}, {com[1]:.4f}, {com[2]:.4f}) m")
