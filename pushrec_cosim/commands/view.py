"""``pushrec view RUN_DIR [--run KEY] [--html FILE] [--mp4 FILE] [--gif FILE]``: a replay.

RUN_DIR is a results folder (``pushrec run --out``, or a study's with ``--run KEY`` when
it holds several runs) or one run's ``runs/<key>.parquet``. Writes one self-contained HTML
page (:mod:`pushrec_cosim.report.replay`; default ``RUN_DIR/view-<key>.html``) and/or
the same replay as a video (``--mp4``, ``--gif``: :mod:`pushrec_cosim.report.video`; no
page then unless ``--html`` is given too). Exit 0 when written, 2 for bad input (one line
on stderr, nothing written).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from pushrec_cosim.cli import print_json


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``pushrec view`` to the sub-command parsers."""
    p = sub.add_parser("view", help="a run's interactive 3D replay as one HTML page")
    p.add_argument("source", type=Path, metavar="RUN_DIR",
                   help="results folder, or one run's runs/<key>.parquet")
    p.add_argument("--run", metavar="KEY", help="the run whose key starts with KEY")
    p.add_argument("--html", type=Path, metavar="FILE",
                   help="write the page here (default RUN_DIR/view-<key>.html)")
    p.add_argument("--mp4", type=Path, metavar="FILE", help="also/only: an MP4 video")
    p.add_argument("--gif", type=Path, metavar="FILE", help="also/only: an animated GIF")
    p.add_argument("--fps", type=float, default=None,
                   help="frames per second of the video (default 25)")
    p.add_argument("--landing-region", action="store_true",
                   help="also draw the feasible landing region (sampled: seconds more)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """``pushrec view``: build the replay of one run and write its page atomically."""
    from pushrec_cosim.config.run import ResolvedRun
    from pushrec_cosim.errors import StudySpecError, require_extra
    from pushrec_cosim.study.export import collect
    from pushrec_cosim.study.outdir import check_out_file
    from pushrec_cosim.study.store import write_atomic

    t0 = time.perf_counter()
    videos = [(k, f) for k, f in (("--mp4", args.mp4), ("--gif", args.gif)) if f is not None]
    want_html = args.html is not None or not videos
    if want_html:
        require_extra("meshcat", "3D replays (pushrec view) need meshcat", "view")
    if args.html is not None:
        check_out_file(args.html, key="--html")
    for key, f in videos:
        check_out_file(f, key=key)
    if args.fps is not None and not 0 < args.fps <= 100:
        raise StudySpecError("the frame rate must be in (0, 100] frames/s", key="--fps",
                             fix=f"got {args.fps}; e.g. --fps 25")
    study, runs = collect(args.source, args.run)
    if len(runs) > 1:
        keys = ", ".join(r.key for r in runs[:3]) + (" ..." if len(runs) > 3 else "")
        raise StudySpecError(f"{len(runs)} runs in this folder ({keys})", file=str(args.source),
                             key="--run", fix="pick one with --run KEY (a key or its start)")
    r = runs[0]
    out = args.html
    if out is None and want_html:
        root = args.source.parent.parent if args.source.is_file() else args.source
        out = check_out_file(root / f"view-{r.key}.html", key="--html")
    if r.status != "done" or "params" not in r.meta:
        raise StudySpecError(f"run {r.key} {r.status}: {r.reason or 'no result'}",
                             file=str(args.source), key="--run",
                             fix="replay a run that finished (status done)")
    resolved = ResolvedRun.model_validate(r.meta["params"])
    res: dict = {"study": study, "key": r.key}
    if videos:
        res["videos"] = _videos(r, resolved, videos, args.fps)
    if not want_html:
        res["time_s"] = round(time.perf_counter() - t0, 3)
        _say(args, res)
        return 0
    from pushrec_cosim.report.replay import replay_html
    from pushrec_cosim.report.replay_scene import build_scene

    scene = build_scene(r.frame, resolved, r.meta.get("summary") or {},
                        title=f"{study}: run {r.key}", landing=args.landing_region)
    page = replay_html(scene)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(out, page.encode())
    size = len(page.encode())
    res.update({"html": str(out), "frames": int(len(scene.times)), "size_bytes": size,
                "time_s": round(time.perf_counter() - t0, 3)})
    _say(args, res)
    return 0


def _videos(r, resolved, videos, fps) -> list[dict]:
    import pandas as pd

    from pushrec_cosim.report.keyframes import Marks
    from pushrec_cosim.report.video import FPS, write_videos

    summary = r.meta.get("summary") or {}
    push = resolved.scenario.push
    row = pd.Series({**summary, "scenario.push.force": list(push.force),
                     "scenario.push.link": push.link, "scenario.push.onset": push.onset,
                     "scenario.push.duration": push.duration})
    env = resolved.environment()
    return write_videos(r.frame, env, Marks.of_row(row), [f for _, f in videos], fps or FPS)


def _say(args: argparse.Namespace, res: dict) -> None:
    if args.json:
        print_json(res)
        return
    for v in res.get("videos", []):
        sys.stderr.write(f"wrote {v['file']} ({v['frames']} frames at {v['fps']:g}/s)\n")
    if "html" in res:
        sys.stderr.write(f"wrote {res['html']} ({res['size_bytes'] / 1e6:.1f} MB, "
                         f"{res['frames']} frames) in {res['time_s']:.1f} s\n")
