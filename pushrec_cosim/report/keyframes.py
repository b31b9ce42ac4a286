"""Keyframe pictures of a run: the VH at t_I, t_BR, t_E and the end of the run.

The logged configurations (``q.*`` columns) nearest these times are rendered by
:func:`pushrec_cosim.plant.render.render_configurations` (PyBullet's CPU renderer). A run
without ``q`` columns has no keyframes; a rendering error is reported, not raised.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from pushrec_cosim.recovery import columns as C
from pushrec_cosim.report.figures import image_to_data_uri

WIDTH, HEIGHT = 320, 240


def keyframe_times(events: dict[str, float], ts: pd.DataFrame) -> list[tuple[str, float]]:
    """The events within the time series (t_I, t_BR, t_E) and its end, s."""
    t = ts[C.T].to_numpy(dtype=float)
    out: list[tuple[str, float]] = [(name, events[name]) for name in ("t_I", "t_BR", "t_E")
                                    if name in events and events[name] <= t[-1] + 1e-9]
    out.append(("end", float(t[-1])))
    return out


def keyframes(ts: pd.DataFrame, env, events: dict[str, float]
              ) -> tuple[list[dict], str | None]:
    """([{"label", "t", "uri"}], note) for one run."""
    joints = C.joint_names_of(list(ts.columns), "q")
    qcols = C.q_names(joints)
    if not joints or not set(qcols) <= set(ts.columns) or C.T not in ts or ts.empty:
        return [], "no logged configurations (q) in this run's time series"
    if env is None:
        return [], "the run's environment could not be loaded"
    times = keyframe_times(events, ts)
    t = ts[C.T].to_numpy(dtype=float)
    idx = [int(np.argmin(np.abs(t - tk))) for _, tk in times]
    qs = [ts[qcols].iloc[i].to_numpy(dtype=float) for i in idx]
    try:
        from pushrec_cosim.plant.render import render_configurations

        pics = render_configurations(env, qs, WIDTH, HEIGHT, yaw_deg=70.0, pitch_deg=-12.0,
                                     distance_m=3.0)
    except Exception as exc:  # noqa: BLE001 (a picture must never break the report)
        return [], f"rendering failed: {type(exc).__name__}: {exc}"
    return [{"label": name, "t": float(t[i]), "uri": image_to_data_uri(p)}
            for (name, _), i, p in zip(times, idx, pics, strict=True)], None
