"""Figures of a designed study: success maps and response curves over its factors.

* two or more factors: a success map for every pair of factors (a cell per pair of
  levels, the share of recovered runs over the other factors' levels);
* every factor: a response curve (share recovered, and mean time to stop of the
  recovered runs, against the factor's levels);
* a design that varies the push's direction or size (:data:`IMPULSE_FACTORS`): the
  largest recoverable impulse per direction as a polar plot
  (:func:`pushrec_cosim.study.analysis.impulse_table`); a design that keeps the impulse
  fixed gets none.

A failed run counts as not recovered.
"""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd

from pushrec_cosim.report.figures import new_figure, to_data_uri

IMPULSE_FACTORS = ("scenario.push.direction_deg", "scenario.push.magnitude")
#: Factors that vary the impulse (a polar plot is drawn when the design has one).
VARIES_IMPULSE = (*IMPULSE_FACTORS, "scenario.push.force", "scenario.push.duration")
#: At most this many factor pairs get a success map.
MAX_MAPS = 6


def recovered_mask(df: pd.DataFrame) -> pd.Series:
    """True for the runs that are done and recovered (None/NaN: not recovered)."""
    if "recovered" not in df:
        return pd.Series(False, index=df.index)
    rec = df["recovered"].map(lambda v: v is True or (not pd.isna(v) and bool(v))
                              if not isinstance(v, list | tuple) else False)
    return (df["status"] == "done") & rec.astype(bool)


_ok = recovered_mask


def _label(factor: str) -> str:
    return factor.split(".", 1)[-1]


def _tick(v: object) -> str:
    """A factor level as a tick label (numbers compact, names as they are)."""
    return f"{v:g}" if isinstance(v, int | float) else str(v)


def cell_limbs(df: pd.DataFrame) -> str:
    """The limbs the runs of one cell chose (summary ``limb``), short.

    ``"R hand"``, ``"L foot, R hand"``; "-" when none changed support.
    """
    names = sorted({str(v) for v in df.get("limb", pd.Series(dtype=object))
                    if isinstance(v, str) and v})
    return ", ".join(f"{n[0].upper()} {n.split('_', 1)[-1]}" for n in names) or "-"


def success_maps(df: pd.DataFrame, factors: list[str], limbs: bool = False
                 ) -> list[tuple[str, str]]:
    """[(caption, data URI)] one per pair of factors.

    ``limbs``: each cell names the limbs its runs chose (:func:`cell_limbs`).
    """
    out = []
    d = df.assign(_ok=_ok(df).astype(float))
    for fx, fy in list(itertools.combinations(factors, 2))[:MAX_MAPS]:
        tab = d.pivot_table(index=fy, columns=fx, values="_ok", aggfunc="mean")
        fig, ax = new_figure(4.6, 3.4)
        z = tab.to_numpy(dtype=float)  # cells as vector quads (imshow would be a raster)
        im = ax.pcolormesh(np.arange(z.shape[1] + 1) - 0.5, np.arange(z.shape[0] + 1) - 0.5,
                           z, cmap="RdYlGn", vmin=0.0, vmax=1.0, edgecolors="face",
                           linewidth=0.3)
        ax.set_xticks(range(len(tab.columns)))
        ax.set_xticklabels([_tick(v) for v in tab.columns], rotation=90)
        ax.set_yticks(range(len(tab.index)))
        ax.set_yticklabels([_tick(v) for v in tab.index])
        if limbs:
            for (iy, y), (ix, x) in itertools.product(enumerate(tab.index),
                                                      enumerate(tab.columns)):
                cell = d[(d[fx] == x) & (d[fy] == y)]
                if len(cell):
                    ax.text(ix, iy, f"{cell_limbs(cell)}\n{int(cell['_ok'].sum())}/"
                            f"{len(cell)}", ha="center", va="center", fontsize=7)
        ax.set_xlabel(_label(fx))
        ax.set_ylabel(_label(fy))
        ax.grid(False)
        fig.colorbar(im, ax=ax, label="share recovered",  # 10 bands: vector, not raster
                     boundaries=np.linspace(0.0, 1.0, 11))
        out.append((f"success map: {_label(fy)} against {_label(fx)}"
                    + ("; in each cell the limbs chosen and the runs recovered" if limbs
                       else ""), to_data_uri(fig)))
    return out


def response_curves(df: pd.DataFrame, factors: list[str]) -> list[tuple[str, str]]:
    """Per factor, the share of recovered runs against its levels: (factor, PNG data URI)."""
    out = []
    d = df.assign(_ok=_ok(df).astype(float))
    for f in factors:
        g = d.groupby(f, sort=True)
        share = g["_ok"].mean()
        fig, ax = new_figure(4.6, 2.8)
        ax.plot(share.index, share.to_numpy(), "o-", color="tab:green", label="share recovered")
        ax.set_ylim(-0.05, 1.05)
        ax.set_xlabel(_label(f))
        ax.set_ylabel("share recovered")
        if "time_to_stop_s" in d:
            tts = d.loc[d["_ok"] > 0].groupby(f)["time_to_stop_s"].mean()
            if tts.notna().any():
                ax2 = ax.twinx()
                ax2.plot(tts.index, tts.to_numpy(), "s--", color="tab:blue", ms=3,
                         label="time to stop (recovered)")
                ax2.set_ylabel("time to stop (s)")
                ax2.grid(False)
                h1, l1 = ax.get_legend_handles_labels()
                h2, l2 = ax2.get_legend_handles_labels()
                ax.legend(h1 + h2, l1 + l2, loc="lower left", frameon=True, framealpha=0.8)
        else:
            ax.legend(loc="lower left")
        out.append((f"response curve over {_label(f)}", to_data_uri(fig)))
    return out


def impulse_polar(df: pd.DataFrame, factors: list[str] | None = None
                  ) -> tuple[str, str, pd.DataFrame] | None:
    """(caption, data URI, table) for a design that varies the impulse, else None.

    ``factors``: the design's (None: do not look at them).
    """
    if factors is not None and not set(factors) & set(VARIES_IMPULSE):
        return None
    if not all(f in df for f in (*IMPULSE_FACTORS, "scenario.push.duration")):
        return None
    from pushrec_cosim.study.analysis import impulse_table

    link = "scenario.push.link"
    groups = (list(df.groupby(link, sort=True)) if link in df and df[link].nunique() > 1
              else [(None, df)])
    tabs = [(name, impulse_table(g)) for name, g in groups]
    tabs = [(name, t) for name, t in tabs if not t.empty]
    if not tabs:
        return None
    fig, ax = new_figure(4.2, 4.2, subplot_kw={"projection": "polar"})
    ax.set_theta_zero_location("N")  # 0 deg = forward (+y), counter-clockwise: 90 = left
    for i, (name, tab) in enumerate(tabs):
        th = np.radians(tab["direction_deg"].to_numpy(dtype=float))
        r = tab["max_recovered_impulse_Ns"].to_numpy(dtype=float)
        rf = tab["min_failed_impulse_Ns"].to_numpy(dtype=float)
        closed = np.append(th, th[:1])
        suffix = "" if name is None else f" ({name})"
        ax.plot(closed, np.append(np.nan_to_num(r), np.nan_to_num(r[:1])), "o-",
                color=f"C{2 + i}", label="largest recovered" + suffix)
        if np.isfinite(rf).any():
            ax.plot(th, rf, "x", color=f"C{2 + i}", label="smallest not recovered" + suffix)
    tab = pd.concat([t.assign(link=name) if name is not None else t for name, t in tabs],
                    ignore_index=True)
    ax.set_title("recoverable impulse per direction (N s)")
    ax.legend(loc="lower left", bbox_to_anchor=(-0.1, -0.15), frameon=False)
    return ("largest recoverable impulse per push direction (0 deg: forward, 90 deg: left)",
            to_data_uri(fig), tab)
