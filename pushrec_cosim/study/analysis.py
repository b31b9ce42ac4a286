"""Study summaries that the report layer and users share."""

from __future__ import annotations

import pandas as pd

from pushrec_cosim.config.constants import VH_MASS_KG

#: Mass of the virtual human, kg (used when the runs do not report ``mass_kg``).


def impulse_table(df: pd.DataFrame, mass_kg: float | None = None) -> pd.DataFrame:
    """Largest recoverable push impulse per direction (``studies/sweeps/impulse.toml``).

    Args:
        df: :func:`pushrec_cosim.study.load` of an impulse study (factors
            ``scenario.push.direction_deg`` and ``scenario.push.magnitude``).
        mass_kg: the body mass; default: the runs' ``mass_kg`` if reported, else the VH's
            mass from :func:`pushrec_cosim.model.vh.model_info`, else 79 kg.

    Returns:
        One row per direction (deg): ``max_recovered_impulse_Ns`` (NaN if none recovered),
        ``max_recovered_impulse_Ns_per_kg``, ``min_failed_impulse_Ns`` (the smallest
        impulse that was not recovered, NaN if none: the bracket of the limit), ``runs``.
        A failed run (infeasible plan, failed QP, crash) counts as not recovered.
    """
    mass = mass_kg or _mass(df)
    d = df.copy()
    d["impulse_Ns"] = d["scenario.push.magnitude"] * d["scenario.push.duration"]
    d["ok"] = (d["status"] == "done") & (d["recovered"] == True)  # noqa: E712 (None-safe)
    rows = []
    for direction, g in d.groupby("scenario.push.direction_deg", sort=True):
        rec = g.loc[g["ok"], "impulse_Ns"]
        bad = g.loc[~g["ok"], "impulse_Ns"]
        best = float(rec.max()) if len(rec) else float("nan")
        rows.append({"direction_deg": float(direction), "max_recovered_impulse_Ns": best,
                     "max_recovered_impulse_Ns_per_kg": best / mass,
                     "min_failed_impulse_Ns": float(bad.min()) if len(bad) else float("nan"),
                     "runs": len(g)})
    out = pd.DataFrame(rows)
    out.attrs["mass_kg"] = mass
    return out


def _mass(df: pd.DataFrame) -> float:
    if "mass_kg" in df and df["mass_kg"].notna().any():
        return float(df["mass_kg"].dropna().iloc[0])
    try:
        from pushrec_cosim.model.vh import model_info

        return float(model_info()["mass"])
    except Exception:  # the VH model is not importable here: the paper's 79 kg
        return VH_MASS_KG
