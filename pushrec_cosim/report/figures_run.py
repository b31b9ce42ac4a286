"""Figures of one run: top view, COM velocity, kinetic energies, normal forces, torques.

Each function returns a PNG data URI, or ``None`` when the run has no data for it (a run
that failed early, the stand-in's reduced time series); the HTML says "not available".
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from pushrec_cosim.recovery import columns as C
from pushrec_cosim.report.figures import new_figure, to_data_uri
from pushrec_cosim.report.geometry import RunGeometry


def _closed(poly: np.ndarray) -> np.ndarray:
    return np.vstack([poly, poly[:1]])


def top_view(g: RunGeometry, title: str = "") -> str:
    """Soles, static regions, X_bd, predicted and actual COM path, P, slope, landing region."""
    fig, ax = new_figure(5.0, 5.6)
    pts: list[np.ndarray] = []
    if g.landing is not None:
        for i, (name, p) in enumerate(g.landing.points_world.items()):
            ok = g.landing.feasible[name]
            ax.scatter(p[~ok, 0], p[~ok, 1], s=3, color="0.8", marker=".",
                       label="landing grid (infeasible)" if i == 0 else None, zorder=1)
            ax.scatter(p[ok, 0], p[ok, 1], s=7, color="tab:green", marker="s", alpha=0.6,
                       label=f"feasible landing P ({name})" if ok.any() else None, zorder=2)
            if ok.any():
                pts.append(p[ok, :2])
    for name, poly in g.slopes.items():
        ax.fill(*_closed(poly).T, color="tan", alpha=0.25, zorder=0)
        ax.plot(*_closed(poly).T, color="peru", lw=1.0, label=f"{name} outline")
    for i, poly in enumerate(g.soles_before.values()):
        ax.fill(*_closed(poly).T, color="0.55", alpha=0.7,
                label="soles at t_BR" if i == 0 else None, zorder=3)
        pts.append(poly)
    if g.sole_after is not None:
        ax.fill(*_closed(g.sole_after).T, color="tab:blue", alpha=0.5, label="new sole at P",
                zorder=3)
        pts.append(g.sole_after)
    if g.region_before is not None and len(g.region_before) >= 3:
        ax.plot(*_closed(g.region_before).T, "k--", lw=1.0, label="static region before",
                zorder=4)
    if g.region_after is not None and len(g.region_after) >= 3:
        ax.plot(*_closed(g.region_after).T, color="tab:blue", ls="--", lw=1.0,
                label="static region after", zorder=4)
        pts.append(g.region_after)
    if g.predicted_com is not None:
        ax.plot(g.predicted_com[:, 0], g.predicted_com[:, 1], color="tab:orange", lw=1.4,
                marker=".", ms=3, label="COM predicted (plan)", zorder=5)
        pts.append(g.predicted_com[:, :2])
    if g.actual_com is not None and len(g.actual_com):
        ax.plot(g.actual_com[:, 0], g.actual_com[:, 1], color="tab:red", lw=1.2,
                label="COM actual", zorder=5)
        pts.append(g.actual_com)
    if g.X_bd is not None:
        ax.plot(g.X_bd[0], g.X_bd[1], "kx", ms=7, mew=1.5, label="X_bd", zorder=6)
        pts.append(g.X_bd[None, :2])
    if g.P is not None:
        ax.plot(g.P[0], g.P[1], marker="*", color="tab:blue", ms=11, ls="none", label="P",
                zorder=6)
        pts.append(g.P[None, :2])
    if g.paper_P is not None:
        ax.plot(g.paper_P[0], g.paper_P[1], marker="P", color="tab:purple", ms=8, ls="none",
                label="P (paper)", zorder=6)
        pts.append(g.paper_P[None, :2])
    if g.touchdown is not None:
        ax.plot(g.touchdown[0], g.touchdown[1], marker="o", mfc="none", color="navy", ms=7,
                ls="none", label="touch-down", zorder=6)
    if pts:
        allp = np.vstack([p for p in pts if len(p)])
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        c, half = 0.5 * (lo + hi), max(0.5 * float(np.max(hi - lo)), 0.3) + 0.1
        ax.set_xlim(c[0] - half, c[0] + half)
        ax.set_ylim(c[1] - half, c[1] + half)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, right)")
    ax.set_ylabel("y (m, forward)")
    ax.set_title(title or "top view")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=3, frameon=False)
    return to_data_uri(fig)


def event_times(row: pd.Series) -> dict[str, float]:
    """t_I, t_B, t_BR, t_E of a run (those that exist), s."""
    out: dict[str, float] = {}
    onset = row.get("scenario.push.onset")
    dur = row.get("scenario.push.duration")
    if onset is not None and not pd.isna(onset):
        out["t_I"] = float(onset)
        if dur is not None and not pd.isna(dur):
            out["t_B"] = float(onset) + float(dur)
    for k in ("t_BR", "t_E"):
        v = row.get(k)
        if v is not None and not pd.isna(v):
            out[k] = float(v)
    return out


def _mark_events(ax, events: dict[str, float]) -> None:
    colors = {"t_I": "tab:gray", "t_B": "tab:purple", "t_BR": "tab:orange", "t_E": "tab:green"}
    for name, t in events.items():
        ax.axvline(t, color=colors.get(name, "k"), ls=":", lw=1.0)
        ax.annotate(name, (t, 1.0), xycoords=("data", "axes fraction"), fontsize=6,
                    ha="left", va="top", color=colors.get(name, "k"), rotation=90)


def _t(ts: pd.DataFrame) -> np.ndarray | None:
    return ts[C.T].to_numpy(dtype=float) if C.T in ts else None


def _time_plot(ts: pd.DataFrame, events: dict[str, float],
               series: list[tuple[str, str]], ylabel: str) -> str | None:
    """Columns of ``ts`` over time with the event markers (PNG data URI).

    None without a time column, series or two samples. ``series``: (column, legend label).
    """
    t = _t(ts)
    if t is None or not series or len(ts) < 2:
        return None
    fig, ax = new_figure(5.0, 2.6)
    for column, label in series:
        ax.plot(t, ts[column], label=label)
    _mark_events(ax, events)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(ylabel)
    ax.legend(loc="best")
    return to_data_uri(fig)


def com_velocity(ts: pd.DataFrame, events: dict[str, float]) -> str | None:
    """COM velocity components over time (PNG data URI), None without the columns."""
    cols = [c for c in C.COM_VEL if c in ts]
    return _time_plot(ts, events, [(c, f"v_{C.split(c)[0][-1]}") for c in cols],
                      "COM velocity (m/s)")


def energies(ts: pd.DataFrame, events: dict[str, float]) -> str | None:
    """E_KCOM and E_KINT over time (PNG data URI), None without the columns."""
    if C.E_KCOM not in ts:
        return None
    series = [(c, label) for c, label in ((C.E_KCOM, "E_KCOM"), (C.E_KINT, "E_KINT"))
              if c in ts]
    return _time_plot(ts, events, series, "kinetic energy (J)")


def normal_forces(ts: pd.DataFrame, events: dict[str, float]) -> str | None:
    """Normal contact force of each limb over time (PNG data URI), None without them."""
    cols = [c for c in (C.vec("force", lb)[2] for lb in C.limbs_of(list(ts.columns)))
            if c in ts]
    return _time_plot(ts, events,
                      [(c, C.split(c)[0].split(".")[1].replace("_", " ")) for c in cols],
                      "normal force (N)")


def torque_envelope(ts: pd.DataFrame, joint_names: list[str] | None,
                    limits_Nm: np.ndarray | None) -> str | None:
    """Per joint: [min, max] of the commanded torque over the run against +-limit."""
    logged = C.joint_names_of(list(ts.columns), "tau")
    if not logged or len(ts) < 1:
        return None
    if joint_names:  # in the model's order, the limits with them
        keep = [i for i, j in enumerate(joint_names) if j in logged]
        names = [joint_names[i] for i in keep]
        if limits_Nm is not None and len(limits_Nm) == len(joint_names):
            limits_Nm = np.asarray(limits_Nm, float)[keep]
    else:
        names, limits_Nm = logged, None
    tau = ts[C.tau_names(names)].to_numpy(dtype=float)
    n = tau.shape[1]
    x = np.arange(n)
    fig, ax = new_figure(7.0, 3.0)
    if limits_Nm is not None and len(limits_Nm) >= n:
        lim = np.asarray(limits_Nm[:n], float)
        ax.bar(x, 2 * lim, bottom=-lim, color="0.9", edgecolor="0.6", width=0.8,
               label="limit")
        ratio = np.max(np.abs(tau), axis=0) / np.maximum(lim, 1e-9)
        over = ratio > 1.0 + 1e-6
    else:
        over = np.zeros(n, bool)
    lo, hi = tau.min(axis=0), tau.max(axis=0)
    ax.bar(x, hi - lo, bottom=lo, color=np.where(over, "tab:red", "tab:blue"), width=0.5,
           label="used (min..max)")
    ax.set_xticks(x)
    ax.set_xticklabels(names, rotation=90, fontsize=5)
    ax.set_ylabel("torque (N m)")
    ax.legend(loc="best")
    return to_data_uri(fig)
