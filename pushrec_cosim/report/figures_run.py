"""Figures of one run: top view, COM, energies, momentum, contacts, COP, joints.

Each function returns an SVG data URI, or ``None`` when the run has no data for it (a run
that failed early, the stand-in's reduced time series); the HTML says "not available".
The time figures show :data:`~pushrec_cosim.report.figures.DETAIL_WINDOW_S` with the
events marked along their top; the derived quantities come from
:mod:`pushrec_cosim.report.series`.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from pushrec_cosim.model.hand import HANDS
from pushrec_cosim.recovery import columns as C
from pushrec_cosim.report.figures import DETAIL_WINDOW_S, mark_events, new_figure, to_data_uri
from pushrec_cosim.report.geometry import RunGeometry
from pushrec_cosim.report.series import RunSeries


def _closed(poly: np.ndarray) -> np.ndarray:
    return np.vstack([poly, poly[:1]])


def _squares(ax, xy: np.ndarray, half: float, color: str, label: str | None,
             zorder: int) -> None:
    """Squares of half side ``half`` at ``xy`` as ONE path (light in SVG, fast in PDF)."""
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path

    if not len(xy):
        return
    sq = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [-1, -1]], float) * half
    verts = (xy[:, None, :] + sq[None]).reshape(-1, 2)
    codes = np.tile([Path.MOVETO, Path.LINETO, Path.LINETO, Path.LINETO, Path.CLOSEPOLY],
                    len(xy))
    ax.add_patch(PathPatch(Path(verts, codes), facecolor=color, edgecolor="none",
                           alpha=0.7, label=label, zorder=zorder))


def top_view(g: RunGeometry, title: str = "") -> str:
    """Soles, static regions, X_bd, predicted and actual COM path, P, slope, landing region."""
    fig, ax = new_figure(5.0, 5.6)
    pts: list[np.ndarray] = []
    if g.landing is not None:
        for i, (name, p) in enumerate(g.landing.points_world.items()):
            ok = g.landing.feasible[name]
            half = 0.25 * g.landing.spacing_m
            _squares(ax, p[~ok, :2], 0.3 * half, "0.75",
                     "landing grid (infeasible)" if i == 0 else None, 1)
            _squares(ax, p[ok, :2], half, "tab:green",
                     f"feasible landing P ({name})" if ok.any() else None, 2)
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
    _square_top_view(ax, pts, min_half_m=0.3, pad_m=0.1)
    ax.set_title(title or "top view")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=3, frameon=False)
    return to_data_uri(fig)


def _square_top_view(ax, pts: list, min_half_m: float, pad_m: float) -> None:
    """A square, equal-aspect world x-y window round the (x, y) points ``pts`` (m).

    Half-width: the larger of half their extent and ``min_half_m``, plus ``pad_m``.
    """
    pts = [p for p in pts if len(p)]
    if pts:
        allp = np.vstack(pts)
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        c, half = 0.5 * (lo + hi), max(0.5 * float(np.max(hi - lo)), min_half_m) + pad_m
        ax.set_xlim(c[0] - half, c[0] + half)
        ax.set_ylim(c[1] - half, c[1] + half)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, right)")
    ax.set_ylabel("y (m, forward)")


def hand_regions(g: RunGeometry, hand: str, title: str = "") -> str | None:
    """The static regions without the hand (the feet at t_BR) and with it.

    With it: the feet and the palm at P. Drawn with the walls' traces, the palm, P and the
    COM's projection (planned and actual path, where it stopped).
    """
    if g.region_before is None and g.region_after is None:
        return None
    fig, ax = new_figure(4.6, 4.6)
    pts: list[np.ndarray] = []
    for i, poly in enumerate(g.slopes.values()):
        ax.plot(*_closed(poly).T, color="peru", lw=2.0,
                label="walls and raised surfaces" if i == 0 else None, zorder=1)
    for i, poly in enumerate(g.soles_before.values()):
        ax.fill(*_closed(poly).T, color="0.6", alpha=0.7,
                label="soles at t_BR" if i == 0 else None, zorder=2)
        pts.append(poly)
    hand_name = hand.replace("_", " ")
    if g.region_before is not None and len(g.region_before) >= 3:
        ax.fill(*_closed(g.region_before).T, color="0.3", alpha=0.12, zorder=2)
        ax.plot(*_closed(g.region_before).T, "k--", lw=1.2,
                label="static region without the hand", zorder=4)
        pts.append(g.region_before)
    if g.region_after is not None and len(g.region_after) >= 3:
        ax.fill(*_closed(g.region_after).T, color="tab:blue", alpha=0.10, zorder=2)
        ax.plot(*_closed(g.region_after).T, color="tab:blue", lw=1.4,
                label=f"static region with the {hand_name}", zorder=4)
        pts.append(g.region_after)
    if g.sole_after is not None:
        ax.plot(*_closed(g.sole_after).T, color="tab:purple", lw=2.5,
                label=f"{hand_name}'s palm at P", zorder=5)
    if g.P is not None:
        ax.plot(g.P[0], g.P[1], marker="*", color="tab:purple", ms=10, ls="none", zorder=6)
    if g.predicted_com is not None:
        ax.plot(g.predicted_com[:, 0], g.predicted_com[:, 1], color="tab:orange", lw=1.3,
                label="COM planned", zorder=5)
        ax.plot(g.predicted_com[0, 0], g.predicted_com[0, 1], "o", color="tab:orange",
                ms=4, zorder=6)
        pts.append(g.predicted_com[:, :2])
    if g.actual_com is not None and len(g.actual_com):
        ax.plot(g.actual_com[:, 0], g.actual_com[:, 1], color="tab:red", lw=1.1,
                label="COM actual", zorder=5)
        ax.plot(*g.actual_com[-1], "s", color="tab:red", ms=4, label="COM at the end",
                zorder=6)
        pts.append(g.actual_com)
    _square_top_view(ax, pts, min_half_m=0.0, pad_m=0.08)
    ax.set_title(title or "static regions")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, frameon=False)
    return to_data_uri(fig)


def event_times(row: pd.Series) -> dict[str, float]:
    """t_I, t_B, t_BR, t_E and the full stop of a run (those that exist), s."""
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
    stop = row.get("time_to_stop_s")
    if "t_I" in out and stop is not None and not pd.isna(stop):
        out["stop"] = out["t_I"] + float(stop)
    return out


def _t(ts: pd.DataFrame) -> np.ndarray | None:
    return ts[C.T].to_numpy(dtype=float) if C.T in ts else None


def _window(t: np.ndarray) -> tuple[float, float]:
    lo, hi = DETAIL_WINDOW_S
    return lo, min(hi, float(t[-1])) if t[-1] > lo else hi


def _rows(n: int, height_in: float = 1.9, width_in: float = 6.4):
    """``n`` axes over a shared time axis, with fixed margins.

    No ``tight_layout`` (half the drawing time): the saved figure's bounding box takes in
    the labels and the legends beside the axes.
    """
    fig, axes = new_figure(width_in, height_in * n + 0.3, nrows=n, sharex=True, squeeze=False)
    fig.subplots_adjust(left=0.1, right=0.72, bottom=0.5 / (height_in * n + 0.3),
                        top=1.0 - 0.35 / (height_in * n + 0.3), hspace=0.12)
    return fig, list(axes[:, 0])


def _finish(fig, axes, t, events, ylabels) -> str:
    for i, (ax, yl) in enumerate(zip(axes, ylabels, strict=True)):
        ax.set_xlim(*_window(t))
        ax.set_ylabel(yl)
        mark_events(ax, events, labels=i == 0)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)
    axes[-1].set_xlabel("t (s)")
    return to_data_uri(fig, layout=False)


def com_motion(ts: pd.DataFrame, events: dict[str, float]) -> str | None:
    """COM position and velocity, world axes, over the detail window."""
    t = _t(ts)
    if t is None or len(ts) < 2 or not set(C.COM_VEL) <= set(ts.columns):
        return None
    has_pos = set(C.COM) <= set(ts.columns)
    fig, axes = _rows(2 if has_pos else 1)
    if has_pos:
        for c, a in zip(C.COM, "xyz", strict=True):
            axes[0].plot(t, ts[c], label=f"COM {a}")
    for c, a in zip(C.COM_VEL, "xyz", strict=True):
        axes[-1].plot(t, ts[c], label=f"v {a}")
    return _finish(fig, axes, t, events,
                   (["COM position (m)"] if has_pos else []) + ["COM velocity (m/s)"])


def energies(ts: pd.DataFrame, events: dict[str, float]) -> str | None:
    """E_KCOM and E_KINT over the detail window, E_KINT's peak marked."""
    t = _t(ts)
    if t is None or len(ts) < 2 or C.E_KCOM not in ts:
        return None
    fig, axes = _rows(1, 2.2)
    ax = axes[0]
    ax.plot(t, ts[C.E_KCOM], label="E_KCOM (COM)")
    if C.E_KINT in ts:
        e = ts[C.E_KINT].to_numpy(float)
        ax.plot(t, e, label="E_KINT (internal)")
        k = int(np.nanargmax(e))
        ax.annotate(f"E_KINT peak {e[k]:.0f} J at {t[k]:.2f} s", (t[k], e[k]),
                    xytext=(10, -2), textcoords="offset points", fontsize=7, va="center",
                    ha="left")
    return _finish(fig, axes, t, events, ["kinetic energy (J)"])


def momentum(s: RunSeries | None, events: dict[str, float]) -> str | None:
    """Centroidal linear (N s) and angular (about the COM, N m s) momentum, world axes."""
    if s is None or s.momentum_linear_Ns is None or s.momentum_angular_Nms is None:
        return None
    fig, axes = _rows(2)
    for i, a in enumerate("xyz"):
        axes[0].plot(s.t, s.momentum_linear_Ns[:, i], label=f"m v {a}")
        axes[1].plot(s.t, s.momentum_angular_Nms[:, i], label=f"L {a}")
    return _finish(fig, axes, s.t, events,
                   ["linear momentum (N s)", "angular momentum\nabout the COM (N m s)"])


def contact_forces(s: RunSeries | None, events: dict[str, float],
                   friction_fraction: float | None = None) -> str | None:
    """Per contact: the force along the surface's normal, and |f_t| / (mu f_n)."""
    if s is None or not s.contacts:
        return None
    fig, axes = _rows(2)
    for i, (limb, c) in enumerate(s.contacts.items()):
        name = limb.replace("_", " ")
        surf = sorted({x for x in c.surface if x})
        axes[0].plot(s.t, c.normal_force_N, color=f"C{i}",
                     label=f"{name} (on {', '.join(surf) or '-'})")
        axes[1].plot(s.t, c.friction_use, color=f"C{i}", label=name)
    axes[1].axhline(1.0, color="k", lw=0.8, label="cone edge (mu)")
    if friction_fraction is not None:
        axes[1].axhline(friction_fraction, color="0.4", ls="--", lw=0.8,
                        label=f"controller's bound ({friction_fraction:g} mu)")
    axes[1].set_ylim(0.0, 1.1)
    hi = np.nanpercentile(np.concatenate([c.normal_force_N for c in s.contacts.values()]),
                          99.0) if any(np.isfinite(c.normal_force_N).any()
                                       for c in s.contacts.values()) else 1.0
    axes[0].set_ylim(0.0, max(1.15 * hi, 10.0))
    peaks = [(float(np.nanmax(c.normal_force_N)), limb) for limb, c in s.contacts.items()
             if np.isfinite(c.normal_force_N).any()]
    if peaks and max(peaks)[0] > 1.15 * hi:
        axes[0].annotate(f"peak {max(peaks)[0]:.0f} N ({max(peaks)[1].replace('_', ' ')}, "
                         "off the axis)", (0.98, 0.95), xycoords="axes fraction", ha="right",
                         va="top", fontsize=7)
    return _finish(fig, axes, s.t, events,
                   ["force along the\nsurface normal (N)", "friction use\n|f_t| / (mu f_n)"])


def cop_paths(s: RunSeries | None, events: dict[str, float]) -> str | None:
    """COP paths in each sole or palm (its frame), its outline drawn; one colour per surface."""
    if s is None or not s.contacts:
        return None
    n = len(s.contacts)
    fig, axes = new_figure(2.1 * n + 0.8, 3.3, ncols=n, squeeze=False)
    for ax, (limb, c) in zip(axes[0], s.contacts.items(), strict=True):
        outline = c.outline_m if c.outline_m is not None else s.sole_outline_m
        if outline is None:
            continue
        poly = np.vstack([outline, outline[:1]])
        ax.fill(*poly.T, color="0.92", zorder=0)
        ax.plot(*poly.T, color="k", lw=1.0, label="palm" if limb in HANDS else "sole")
        surfaces = [x for x in dict.fromkeys(c.surface) if x]
        for j, surf in enumerate(surfaces):
            m = np.array([x == surf for x in c.surface]) & np.isfinite(c.cop_sole_m[:, 0])
            if m.any():
                xy = np.where(m[:, None], c.cop_sole_m, np.nan)  # gaps where not on it
                ax.plot(xy[:, 0], xy[:, 1], "-", lw=1.2, color=f"C{j + 2}",
                        label=f"COP on {surf}")
        ax.set_aspect("equal")
        ax.set_xlim(poly[:, 0].min() - 0.03, poly[:, 0].max() + 0.03)
        ax.set_ylim(poly[:, 1].min() - 0.03, poly[:, 1].max() + 0.03)
        ax.set_title(limb.replace("_", " "))
        ax.set_xlabel("x (m)")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), frameon=False)
    axes[0][0].set_ylabel("y (m; sole: toes +)")
    return to_data_uri(fig)


def joints(s: RunSeries | None, events: dict[str, float]) -> str | None:
    """Torque and speed of the most loaded joints as a share of their limits."""
    if s is None or not s.joints:
        return None
    fig, axes = _rows(2)
    for i, j in enumerate(s.joints):
        axes[0].plot(s.t, j.tau_Nm / j.tau_limit_Nm, color=f"C{i}",
                     label=f"{j.name} (limit {j.tau_limit_Nm:g} N m)")
        if j.speed_rad_s is not None:
            axes[1].plot(s.t, j.speed_rad_s / j.speed_limit_rad_s, color=f"C{i}",
                         label=f"{j.name} (limit {j.speed_limit_rad_s:g} rad/s)")
    for ax in axes:
        for y in (-1.0, 1.0):
            ax.axhline(y, color="k", lw=0.8, ls="--")
        ax.set_ylim(-1.15, 1.15)
    return _finish(fig, axes, s.t, events, ["torque / limit", "speed / limit"])
