"""A paper case in its table's own layout (Tables III-V): paper / ours / difference / verdict.

The rows are the paper's: the push (f_pert, Δt), the COM position and velocity after Δt,
w_ω, w_v, P and the computation time of the offline operations. The published values come
only from the study file's ``[reference]`` (checked ones with their tolerance; inputs and
the computation time with ``check = false``, shown, not checked); ours from the run. Also
whether the published P lies inside our feasible landing region (from the report's
sampled region, :class:`~pushrec_cosim.simple_model.landing_region.LandingRegion`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pushrec_cosim.report.data import is_missing

#: The paper's rows: (run field or parameter, label, unit).
ROWS = (("scenario.push.force", "perturbation force f_pert", "N"),
        ("scenario.push.duration", "duration of f_pert, Δt", "s"),
        ("com_after_push", "COM position after Δt", "m"),
        ("com_vel_after_push", "COM velocity after Δt", "m/s"),
        ("method.w_omega", "w_ω", "-"),
        ("method.w_v", "w_v", "-"),
        ("P", "position of the new foot contact P", "m"),
        ("offline_time_s", "computation time of the offline operations", "s"))
#: Two inputs are the same below this difference.
SAME = 1e-9


def _vec(x: Any) -> np.ndarray | None:
    if x is None or (not hasattr(x, "__len__") and is_missing(x)) or isinstance(x, str):
        return None
    try:
        v = np.atleast_1d(np.asarray(x, dtype=float))
    except (TypeError, ValueError):
        return None
    return v if np.all(np.isfinite(v)) else None


def _text(v: np.ndarray | None, signed: bool = False) -> str:
    if v is None:
        return "-"
    f = "{:+.3f}" if signed else "{:.3f}"
    s = [f.format(float(x)) for x in v]
    return s[0] if len(s) == 1 else "(" + ", ".join(s) + ")"


def paper_rows(row: Any, published: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """The table's rows for one run (``row``: its summary and parameters), in ROWS order.

    Each: ``quantity``, ``unit``, ``paper``, ``ours``, ``diff`` (text), ``verdict``
    (``ok``/``MISS`` within ``tol``; ``same``/``differs`` for an input; for the
    computation time how many times faster or slower, not checked), ``ok`` (None when
    not checked). Rows without a published value are left out.
    """
    out = []
    for key, label, unit in ROWS:
        spec = published.get(key)
        if spec is None:
            continue
        paper, ours = _vec(spec.get("value")), _vec(row.get(key))
        diff = ours - paper if paper is not None and ours is not None \
            and ours.shape == paper.shape else None
        ok: bool | None = None
        if ours is None or diff is None:
            verdict = "MISS" if spec.get("check", True) else "-"
            ok = False if spec.get("check", True) else None
        elif spec.get("check", True):
            ok = bool(np.max(np.abs(diff)) <= float(spec.get("tol") or 0.0) + 1e-9)
            verdict = "ok" if ok else "MISS"
        elif key == "offline_time_s" and paper is not None:
            r = float(paper[0]) / max(float(ours[0]), 1e-12)
            verdict = (f"{r:.1f}x faster" if r >= 1 else f"{1 / r:.1f}x slower") + \
                " (other machine, not checked)"
        else:
            verdict = "same" if np.max(np.abs(diff)) <= SAME else "differs"
        tol = spec.get("tol") if spec.get("check", True) else None
        out.append({"key": key, "quantity": label, "unit": unit, "paper": _text(paper),
                    "ours": _text(ours), "diff": _text(diff, signed=True), "verdict": verdict,
                    "ok": ok, "tol": None if tol is None else float(tol)})
    return out


def reachability(landing, paper_P: Any) -> str | None:
    """A sentence: does the published P lie inside our sampled feasible landing region?

    Inside: the grid sample nearest to it is feasible and within half a cell's diagonal
    (spacing / sqrt 2: a point inside the sampled grid is never farther from a sample).
    None without a region or a published P.
    """
    P = _vec(paper_P)
    if landing is None or P is None or P.shape != (3,):
        return None
    pts = [np.asarray(p, float) for p in landing.points_world.values()]
    feas = [np.asarray(landing.feasible[k], bool) for k in landing.points_world]
    if not pts or not sum(len(p) for p in pts):
        return "No landing region was sampled, so the published P cannot be placed in it."
    allp, ok = np.vstack(pts), np.concatenate(feas)
    d = np.linalg.norm(allp - P, axis=1)
    i = int(np.argmin(d))
    p_txt = _text(P)
    spacing = float(landing.spacing_m)
    cell = spacing / np.sqrt(2.0) + 1e-6
    if ok[i] and d[i] <= cell:
        return (f"The published P {p_txt} m lies inside our feasible landing region (the "
                f"nearest sample, {d[i]:.3f} m away, is feasible; samples every "
                f"{spacing:g} m).")
    df = float(np.min(d[ok])) if ok.any() else None
    near = (f"the nearest feasible landing sample is {df:.3f} m away" if df is not None
            else "no sample is feasible")
    where = ("beyond the sampled candidate region" if d[i] > cell
             else "on an infeasible sample")
    return (f"The published P {p_txt} m lies outside our feasible landing region ({where}; "
            f"{near}; samples every {spacing:g} m).")
