"""A run's replay as a video (MP4 or GIF): the keyframes' pictures at a fixed frame rate.

The frames are :func:`~pushrec_cosim.report.keyframes.render_marked`'s (PyBullet's CPU
renderer, the run's camera, P, the push arrow while it acts, the time) at the logged
samples nearest ``t_0, t_0 + 1/fps, ...``; written with imageio (the ``video`` extra:
imageio, and imageio-ffmpeg for MP4, whose wheel ships ffmpeg: nothing is downloaded).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from pushrec_cosim.errors import StudySpecError, require_extra
from pushrec_cosim.recovery import columns as C

#: Frames per second of the videos.
FPS = 25
#: Video formats by file suffix.
FORMATS = (".mp4", ".gif")


def frame_times(ts: pd.DataFrame, fps: float = FPS) -> np.ndarray:
    """The times of the video's frames, s: from the first sample to the last at ``fps``."""
    t = ts[C.T].to_numpy(float)
    n = int(np.floor((t[-1] - t[0]) * fps + 1e-9)) + 1
    return t[0] + np.arange(n) / fps


def write_videos(ts: pd.DataFrame, env, marks, paths: Sequence[str | Path],
                 fps: float = FPS, width: int = 480, height: int = 360) -> list[dict]:
    """Write the video of a run to each of ``paths`` (``.mp4``, ``.gif``; rendered once).

    Returns ``[{file, frames, fps}]``.

    Raises :class:`StudySpecError` for another suffix or a run without configurations,
    :class:`~pushrec_cosim.errors.MissingExtra` without imageio (``pip install
    'pushrec-cosim[video]'``).
    """
    from pushrec_cosim.report.keyframes import render_marked
    from pushrec_cosim.study.store import write_atomic

    outs = [Path(p) for p in paths]
    for p in outs:
        if p.suffix.lower() not in FORMATS:
            raise StudySpecError(f"cannot write a {p.suffix or 'suffix-less'} video",
                                 key=str(p), fix="give a .mp4 or .gif file")
    qcols = [c for c in ts.columns if C.split(c)[0].startswith("q.")]
    if C.T not in ts or len(ts) < 1 or not qcols:
        raise StudySpecError("this run has no logged configurations (q.* columns) to film",
                             key="RUN_DIR", fix="give a closed-loop run that finished")
    iio = require_extra("imageio.v3", "videos (pushrec view --mp4/--gif) need imageio",
                        "video")
    times = frame_times(ts, fps)
    frames = [rgb for _, _, rgb in render_marked(
        ts, env, marks, [("", float(t)) for t in times], width, height,
        push_from_label="none")]
    stack = np.stack(frames)
    out = []
    for p in outs:
        if p.suffix.lower() == ".gif":
            data = iio.imwrite("<bytes>", stack, extension=".gif", duration=1000.0 / fps,
                               loop=0)
        else:
            require_extra("imageio_ffmpeg", "MP4 videos need imageio-ffmpeg", "video")
            data = iio.imwrite("<bytes>", stack, extension=".mp4", plugin="FFMPEG", fps=fps,
                               macro_block_size=8)
        p.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(p, data)
        out.append({"file": str(p), "frames": len(frames), "fps": fps})
    return out
