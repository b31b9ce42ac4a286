"""Segment inertial parameters of the virtual human (VH), from de Leva's male table.

Source (data below, male columns of Table 4):
    P. de Leva (1996), "Adjustments to Zatsiorsky-Seluyanov's segment inertia
    parameters", Journal of Biomechanics 29(9):1223-1230.
    Reference subject: stature 1741 mm, mass 73.0 kg.

Each segment is given by two landmarks (origin, end), its length (mm, reference
subject), its mass (% of body mass), its centre of mass (COM, % of the length from the
origin) and its radii of gyration about the COM (% of the length) about the sagittal
(antero-posterior, world y), transverse (medio-lateral, world x) and longitudinal
(segment long axis) axes. Landmarks: VERT vertex, CERV cervicale (C7), SUPR
suprasternale, XYPH xiphoid, OMPH omphalion, MIDH mid hip joint centres, SJC/EJC/WJC
shoulder/elbow/wrist joint centres, MET3 3rd metacarpale, HJC/KJC hip/knee joint
centres, LMAL lateral malleolus, HEEL/TTIP heel and tip of the longest toe.

Scaling to the VH (paper Section IV: 1.46 m, 79 kg): lengths are scaled by
``1.46 / 1.741``; masses are de Leva's fractions of 79 kg, except for one documented
compromise (:func:`trunk_mass_factor`): with de Leva's fractions the standing COM of a
1.46 m body is 0.834 m above the soles, 0.026 m below the 0.86 m the paper's Tables III-V
report at the end of the push (outside the +-0.02 m we accept). We keep the COM height:
the three trunk segments' mass fractions are multiplied by a factor ``f`` (1.367) and all
fractions are renormalised to 79 kg, which moves 6.1 kg from the limbs and head to the
trunk (trunk 34.3 -> 40.5 kg, 51 % of the body mass instead of 43.5 %). A 79 kg, 1.46 m
person (BMI 37) carries most of the excess mass on the trunk, so this is also the
plausible direction of the change.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pushrec_cosim.config.constants import VH_MASS_KG, VH_STATURE_M

#: de Leva's reference subject (male), m and kg.
DE_LEVA_STATURE_M = 1.741
DE_LEVA_MASS_KG = 73.0

#: The VH of the paper (Section IV), m and kg.
#: Standing COM height above the soles, m (paper Tables III-V: COM z = 0.86 m).
VH_COM_HEIGHT_M = 0.86

DE_LEVA_CITATION = ("P. de Leva (1996), Adjustments to Zatsiorsky-Seluyanov's segment "
                    "inertia parameters, J. Biomech. 29(9):1223-1230, Table 4 (males)")


@dataclass(frozen=True)
class SegmentParams:
    """One row of de Leva's Table 4 (male), reference-subject units (mm, %)."""

    origin: str
    end: str
    length_mm: float
    mass_pct: float
    com_pct: float
    r_sagittal_pct: float
    r_transverse_pct: float
    r_longitudinal_pct: float


#: de Leva (1996) Table 4, males. The head is the VERT-CERV definition (head + neck, same
#: mass as VERT-MIDG); the trunk is split into its upper, middle and lower parts
#: (SUPR-XYPH-OMPH-MIDH), whose masses add up to the whole trunk's 43.46 %.
DE_LEVA_MALE: dict[str, SegmentParams] = {
    "head": SegmentParams("VERT", "CERV", 242.9, 6.94, 50.02, 30.3, 31.5, 26.1),
    "upper_trunk": SegmentParams("SUPR", "XYPH", 170.7, 15.96, 29.99, 71.6, 45.4, 65.9),
    "mid_trunk": SegmentParams("XYPH", "OMPH", 215.5, 16.33, 45.02, 48.2, 38.3, 46.8),
    "lower_trunk": SegmentParams("OMPH", "MIDH", 145.7, 11.17, 61.15, 61.5, 55.1, 58.7),
    "upper_arm": SegmentParams("SJC", "EJC", 281.7, 2.71, 57.72, 28.5, 26.9, 15.8),
    "forearm": SegmentParams("EJC", "WJC", 268.9, 1.62, 45.74, 27.6, 26.5, 12.1),
    "hand": SegmentParams("WJC", "MET3", 86.2, 0.61, 79.00, 62.8, 51.3, 40.1),
    "thigh": SegmentParams("HJC", "KJC", 422.2, 14.16, 40.95, 32.9, 32.9, 14.9),
    "shank": SegmentParams("KJC", "LMAL", 434.0, 4.33, 44.59, 25.5, 24.9, 10.3),
    "foot": SegmentParams("HEEL", "TTIP", 258.1, 1.37, 44.15, 25.7, 24.5, 12.4),
}

#: Segments present twice (left and right).
BILATERAL = ("upper_arm", "forearm", "hand", "thigh", "shank", "foot")
#: Segments whose mass is scaled by the COM-height compromise.
TRUNK = ("upper_trunk", "mid_trunk", "lower_trunk")

#: Length scale factor from de Leva's subject to the VH.
LENGTH_SCALE = VH_STATURE_M / DE_LEVA_STATURE_M


def segment_length_m(name: str) -> float:
    """Segment length of the VH (origin to end landmark), m."""
    return DE_LEVA_MALE[name].length_mm * 1e-3 * LENGTH_SCALE


def segment_com_from_origin_m(name: str) -> float:
    """Distance of the segment COM from its origin landmark along the segment, m."""
    return DE_LEVA_MALE[name].com_pct * 1e-2 * segment_length_m(name)


def mass_fractions(trunk_factor: float = 1.0) -> dict[str, float]:
    """Fraction of the body mass per segment (one side for bilateral ones), sums to 1.

    ``trunk_factor`` multiplies the trunk segments' de Leva fractions before the
    renormalisation (see the module docstring).
    """
    raw = {k: p.mass_pct * (trunk_factor if k in TRUNK else 1.0)
           for k, p in DE_LEVA_MALE.items()}
    total = sum(v * (2.0 if k in BILATERAL else 1.0) for k, v in raw.items())
    return {k: v / total for k, v in raw.items()}


def trunk_mass_factor(com_heights_m: dict[str, float],
                      target_com_height_m: float = VH_COM_HEIGHT_M,
                      extra_moment_kgm: float = 0.0) -> float:
    """Trunk mass factor ``f`` that puts the standing COM at ``target_com_height_m``.

    Args:
        com_heights_m: standing COM height above the soles of every segment, m (both
            sides of a bilateral segment are at the same height).
        target_com_height_m: the whole-body COM height wanted, m.
        extra_moment_kgm: a correction of the total vertical mass moment (kg m) that
            does not depend on ``f`` (the auxiliary link masses of the URDF builder).

    With de Leva's fractions p, the COM height is (f B + A) / (f Pb + Pa) + extra / M,
    where B, A are the sums of p z over the trunk and over the other segments and Pb,
    Pa the sums of p; solved in closed form for f.
    """
    base = mass_fractions(1.0)
    weight = {k: base[k] * (2.0 if k in BILATERAL else 1.0) for k in base}
    b_moment = sum(weight[k] * com_heights_m[k] for k in TRUNK)
    a_moment = sum(weight[k] * com_heights_m[k] for k in base if k not in TRUNK)
    pb = sum(weight[k] for k in TRUNK)
    pa = 1.0 - pb
    target = target_com_height_m - extra_moment_kgm / VH_MASS_KG
    return (target * pa - a_moment) / (b_moment - target * pb)


def diagonal_inertia_kgm2(name: str, mass_kg: float, long_axis: str = "z",
                          swap_sagittal_transverse: bool = False) -> np.ndarray:
    """Principal moments of inertia about the segment COM in world-aligned axes, kg m^2.

    Returns ``(Ixx, Iyy, Izz)`` where x is medio-lateral (transverse radius), y is
    antero-posterior (sagittal radius) and the segment long axis (``"z"`` for vertical
    segments, ``"y"`` for the foot) takes the longitudinal radius. For the foot the
    sagittal radius goes about x and the transverse one about z (its two axes normal
    to the long axis). ``swap_sagittal_transverse`` exchanges the x and y moments: the
    forearm and hand hang in the neutral posture (palms facing the thighs), turned by
    90 deg about the vertical from de Leva's anatomical position (palms forward).
    """
    p = DE_LEVA_MALE[name]
    length = segment_length_m(name)

    def moment(r_pct: float) -> float:
        return mass_kg * (r_pct * 1e-2 * length) ** 2

    i_sag, i_tr, i_long = (moment(p.r_sagittal_pct), moment(p.r_transverse_pct),
                           moment(p.r_longitudinal_pct))
    if long_axis == "y":
        return np.array([i_sag, i_long, i_tr])
    ixx, iyy = (i_sag, i_tr) if swap_sagittal_transverse else (i_tr, i_sag)
    return np.array([ixx, iyy, i_long])
