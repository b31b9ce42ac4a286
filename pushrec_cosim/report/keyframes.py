"""Pictures of a run: keyframes (t_BR, mid-swing, touch-down, stop) and the video's frames.

The logged configurations (``q.*`` columns) are rendered by
:func:`pushrec_cosim.plant.render.render_configurations` (PyBullet's CPU renderer) from a
camera chosen per run (:func:`choose_camera`: from the side of the step, so that the
stepping leg is seen against the slope or the ground, a little behind and above), and
marked: P (the planned new contact) as a ring, the push as an arrow on the pushed link
(at t_BR: the push that just ended), the time. A run without ``q`` columns has no
pictures; a rendering error is reported, not raised.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from pushrec_cosim.recovery import columns as C
from pushrec_cosim.report.data import is_missing
from pushrec_cosim.report.figures import image_to_data_uri

WIDTH, HEIGHT = 480, 360
#: Vertical field of view of the pictures, deg.
FOV_DEG = 40.0
#: Camera distance from its target, m, and height above it, m.
CAMERA_DISTANCE_M = 2.7
CAMERA_RISE_M = 0.6
#: Push arrow length per newton, m/N.
ARROW_M_PER_N = 1e-3


@dataclass(frozen=True)
class Marks:
    """What the pictures mark: P (or None) and the push (force N, link, window s)."""

    P: np.ndarray | None
    force_N: np.ndarray
    link: str
    onset_s: float
    duration_s: float

    @classmethod
    def of_row(cls, row) -> Marks:
        """The marks of a run from its summary row (P, ``scenario.push.*``)."""
        P = row.get("P")
        P = None if P is None or (not hasattr(P, "__len__") and is_missing(P)) \
            else np.asarray(P, float)
        force = row.get("scenario.push.force")
        return cls(P, np.zeros(3) if force is None else np.asarray(force, float),
                   str(row.get("scenario.push.link") or ""),
                   float(row.get("scenario.push.onset") or 0.0),
                   float(row.get("scenario.push.duration") or 0.0))


def keyframe_times(events: dict[str, float], ts: pd.DataFrame) -> list[tuple[str, float]]:
    """t_BR, mid-swing, touch-down (t_E) and the full stop (else the end), s."""
    t = ts[C.T].to_numpy(dtype=float)
    out: list[tuple[str, float]] = []
    if "t_BR" in events:
        out.append(("t_BR", events["t_BR"]))
    if "t_BR" in events and "t_E" in events:
        out.append(("mid-swing", 0.5 * (events["t_BR"] + events["t_E"])))
    if "t_E" in events:
        out.append(("touch-down", events["t_E"]))
    if "stop" in events and events["stop"] <= t[-1] + 1e-9:
        out.append(("stop", events["stop"]))
    else:
        out.append(("end", float(t[-1])))
    return [(n, tk) for n, tk in out if tk <= t[-1] + 1e-9]


def choose_camera(q_start: np.ndarray, P: np.ndarray | None, left_side: bool = True
                  ) -> tuple[np.ndarray, np.ndarray]:
    """``(eye, target)`` seeing the step from its side (world, m).

    The camera looks across the step direction (pelvis to P), from the stepping side
    (the VH's left for a left foot, -x), a little from behind and above; without P,
    from the front-left.
    """
    base = np.asarray(q_start[:3], float)
    d = np.array([0.0, 1.0]) if P is None else np.asarray(P[:2], float) - base[:2]
    if np.linalg.norm(d) < 0.05:
        d = np.array([0.0, 1.0])
    d = d / np.linalg.norm(d)
    side = np.array([-d[1], d[0]])  # d turned +90 deg
    if (side[0] > 0) == left_side:
        side = -side
    look = side - 0.45 * d
    look /= np.linalg.norm(look)
    mid = base[:2] if P is None else 0.5 * (base[:2] + np.asarray(P[:2], float))
    target = np.array([mid[0], mid[1], 0.6 if P is None else 0.55 + 0.5 * float(P[2])])
    eye = target + np.array([*(CAMERA_DISTANCE_M * look), CAMERA_RISE_M])
    return eye, target


def project(points_world: np.ndarray, eye: np.ndarray, target: np.ndarray,
            width: int = WIDTH, height: int = HEIGHT, fov_deg: float = FOV_DEG
            ) -> np.ndarray:
    """Pixel (u right, v down) of world points (N, 3) in the pinhole camera's picture.

    The same camera as PyBullet's ``computeViewMatrix(eye, target, z up)`` with a
    vertical field of view ``fov_deg``; points behind the camera are NaN.
    """
    f = np.asarray(target, float) - np.asarray(eye, float)
    f /= np.linalg.norm(f)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    rel = np.atleast_2d(points_world) - eye
    xc, yc, zc = rel @ r, rel @ u, rel @ f
    k = 0.5 * height / np.tan(np.radians(fov_deg) / 2)
    out = np.column_stack([0.5 * width + k * xc / zc, 0.5 * height - k * yc / zc])
    out[zc <= 1e-6] = np.nan
    return out


def _font(size: int):
    from matplotlib import font_manager
    from PIL import ImageFont

    return ImageFont.truetype(font_manager.findfont("DejaVu Sans"), size)


def _mark(rgb: np.ndarray, eye, target, marks: Marks, link_world: np.ndarray | None,
          label: str, show_push: bool) -> np.ndarray:
    from PIL import Image, ImageDraw

    img = Image.fromarray(rgb)
    draw = ImageDraw.Draw(img)
    h = img.size[1]
    if marks.P is not None:
        (u, v), = project(marks.P[None], eye, target, img.size[0], h)
        if np.isfinite(u):
            draw.ellipse([u - 9, v - 5, u + 9, v + 5], outline=(20, 60, 200), width=3)
            draw.text((u + 11, v - 8), "P", fill=(20, 60, 200), font=_font(15))
    if show_push and link_world is not None and np.linalg.norm(marks.force_N) > 0:
        tail = link_world - marks.force_N * ARROW_M_PER_N
        (u0, v0), (u1, v1) = project(np.vstack([tail, link_world]), eye, target,
                                     img.size[0], h)
        if np.all(np.isfinite([u0, v0, u1, v1])):
            draw.line([u0, v0, u1, v1], fill=(200, 30, 30), width=4)
            a = np.arctan2(v1 - v0, u1 - u0)
            for s in (-1, 1):
                draw.line([u1, v1, u1 - 14 * np.cos(a + s * 0.5),
                           v1 - 14 * np.sin(a + s * 0.5)], fill=(200, 30, 30), width=4)
            f = np.linalg.norm(marks.force_N)
            draw.text((u0 - 10, v0 - 22), f"push {f:.0f} N", fill=(200, 30, 30),
                      font=_font(14))
    draw.rectangle([0, 0, 10 + 9 * len(label), 22], fill=(255, 255, 255))
    draw.text((5, 3), label, fill=(0, 0, 0), font=_font(14))
    return np.asarray(img)


def render_marked(ts: pd.DataFrame, env, marks: Marks, times: list[tuple[str, float]],
                  width: int = WIDTH, height: int = HEIGHT, push_from_label: str = "t_BR"
                  ) -> list[tuple[str, float, np.ndarray]]:
    """``[(label, t, rgb)]`` at the logged samples nearest ``times``, marked (module doc).

    The push arrow is drawn while the push acts, and in the picture labelled
    ``push_from_label`` (the push that just ended). Raises what the renderer raises.
    """
    import pinocchio as pin

    from pushrec_cosim.model.vh import build_vh
    from pushrec_cosim.plant.render import render_configurations
    from pushrec_cosim.report.geometry import _vh_model

    vh = build_vh()
    qcols = C.q_names(vh.joint_names)
    t = ts[C.T].to_numpy(dtype=float)
    idx = [int(np.argmin(np.abs(t - tk))) for _, tk in times]
    q_all = ts[qcols].to_numpy(float)
    qs = [q_all[i] for i in idx]
    eye, target = choose_camera(q_all[0], marks.P)
    pics = render_configurations(env, qs, width, height, cameras=[(eye, target)] * len(qs),
                                 fov_deg=FOV_DEG)
    _, model, data = _vh_model()
    fid = model.getFrameId(marks.link) if marks.link and model.existFrame(marks.link) else None
    out = []
    for (label, _), i, pic in zip(times, idx, pics, strict=True):
        link = None
        if fid is not None:
            pin.framesForwardKinematics(model, data, q_all[i])
            link = np.array(data.oMf[fid].translation)
        acting = marks.onset_s - 1e-9 <= t[i] < marks.onset_s + marks.duration_s - 1e-9
        out.append((label, float(t[i]),
                    _mark(pic, eye, target, marks, link, f"{label}  t = {t[i]:.2f} s",
                          acting or label == push_from_label)))
    return out


def keyframes(ts: pd.DataFrame, env, events: dict[str, float], marks: Marks | None = None
              ) -> tuple[list[dict], str | None]:
    """([{"label", "t", "uri"}], note) for one run."""
    joints = C.joint_names_of(list(ts.columns), "q")
    qcols = C.q_names(joints)
    if not joints or not set(qcols) <= set(ts.columns) or C.T not in ts or ts.empty:
        return [], "no logged configurations (q) in this run's time series"
    if env is None:
        return [], "the run's environment could not be loaded"
    marks = marks or Marks(None, np.zeros(3), "", 0.0, 0.0)
    try:
        pics = render_marked(ts, env, marks, keyframe_times(events, ts))
    except Exception as exc:  # noqa: BLE001 (a picture must never break the report)
        return [], f"rendering failed: {type(exc).__name__}: {exc}"
    return [{"label": label, "t": tk, "uri": image_to_data_uri(p)}
            for label, tk, p in pics], None

