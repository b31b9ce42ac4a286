"""``pushrec study run FILE`` and ``pushrec study status DIR``: designed experiments.

The run function is ``PUSHREC_RUN_FN`` (``module:function``) if set, else the study's
``[study] run_fn``, else ``pushrec_cosim.run:run``. Progress goes to stderr; ``--json``
prints one object on stdout. Exit 0 when the study ran (failed runs are results), 2 on
bad input (one line naming the file and key; nothing is written). A design of more than
``--max-runs`` runs (default 10,000) is refused before anything is made; a results folder
holding another study is refused unless ``--force``. Summaries count outcomes (recovered,
fell, ..., failed: :mod:`pushrec_cosim.study.summary`).
"""

from __future__ import annotations

import argparse

from pushrec_cosim.cli import print_json
from pushrec_cosim.config.defaults import MAX_RUNS as DEFAULT_MAX_RUNS


def check_count(n: int, flag: str) -> None:
    """Refuse a count flag below 1 (one line, exit 2)."""
    from pushrec_cosim.errors import StudySpecError

    if n < 1:
        raise StudySpecError(f"must be >= 1, got {n}", key=flag)


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``pushrec study run`` and ``pushrec study status`` to the sub-command parsers."""
    p = sub.add_parser("study", help="run designed experiments from a study file")
    ssub = p.add_subparsers(dest="study_command", metavar="ACTION", required=True)
    run = ssub.add_parser("run", help="run every pending run of a study (resumable)")
    run.add_argument("file", help="study TOML file")
    run.add_argument("--out", help="results folder (default: results/<study name>)")
    run.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    run.add_argument("--executor", choices=("local", "dask"), default="local")
    run.add_argument("--scheduler", help="Dask scheduler address (default: a local cluster)")
    run.add_argument("--max-runs-per-worker", type=int, default=20,
                     help="recycle a local worker process after this many runs (default 20)")
    run.add_argument("--retry-failed", action="store_true",
                     help="run again the runs recorded as failed")
    run.add_argument("--max-runs", type=int, default=DEFAULT_MAX_RUNS, metavar="N",
                     help=f"refuse a design of more than N runs (default {DEFAULT_MAX_RUNS})")
    run.add_argument("--force", action="store_true",
                     help="write into a folder that holds another study's results")
    run.add_argument("--json", action="store_true", help="one JSON object on stdout")
    run.set_defaults(func=run_run)
    st = ssub.add_parser("status", help="done / failed / pending runs of a results folder")
    st.add_argument("dir", help="results folder of a `pushrec study run`")
    st.add_argument("--json", action="store_true", help="one JSON object on stdout")
    st.set_defaults(func=run_status)
    rb = ssub.add_parser("robustness", help="the robustness benchmark's summary of a results "
                         "folder (studies/benchmarks/push_grid.toml)")
    rb.add_argument("dir", help="results folder of a push-grid study")
    rb.add_argument("--against", metavar="REF_DIR",
                    help="also the share of outcomes that agree with this folder's grid")
    rb.add_argument("--json", action="store_true", help="one JSON object on stdout")
    rb.set_defaults(func=run_robustness)


def run_run(args: argparse.Namespace) -> int:
    """``pushrec study run``: run every pending run of the study into its results folder."""
    from pushrec_cosim.study.study import load_study
    from pushrec_cosim.study.summary import format_counts

    check_count(args.max_runs, "--max-runs")
    study = load_study(args.file, max_runs=args.max_runs)  # everything, before any write
    from pushrec_cosim.study.runner import run_study

    out = args.out or f"results/{study.name}"
    result = run_study(study, out, executor=args.executor, workers=args.workers,
                       scheduler=args.scheduler, max_runs_per_worker=args.max_runs_per_worker,
                       retry_failed=args.retry_failed, force=args.force)
    if args.json:
        print_json(result)
    else:
        print(f"{result['study']}: {format_counts(result['outcomes'])}; "
              f"{result['pending']} pending of {result['total']} "
              f"({result['ran']} ran, {result['skipped']} already finished) -> "
              f"{result['results']}")
        for why, n in result["recomputed"].items():
            print(f"  {n} run(s) recomputed: the stored results were made with {why}")
    return 0


def run_status(args: argparse.Namespace) -> int:
    """``pushrec study status``: done, failed and pending runs of a results folder."""
    from pushrec_cosim.study.store import Store

    st = Store(args.dir).status()
    if args.json:
        print_json(st)
        return 0
    from pushrec_cosim.study.summary import format_counts

    print(f"{st['study']} ({st['dir']}): {format_counts(st['outcomes'])}; "
          f"{st['pending']} pending of {st['total']}")
    for f in st["failed_runs"]:
        print(f"  failed {f['key']} {f['point']}: {f['reason']}")
    return 0


def run_robustness(args: argparse.Namespace) -> int:
    """``pushrec study robustness``: per direction and push link, the recovered impulses."""
    from pushrec_cosim.study.robustness import agreement, robustness_summary

    df = _grid(args.dir, "dir")
    summary = robustness_summary(df)
    if args.against:
        summary["agreement"] = agreement(df, _grid(args.against, "--against"))
    if args.json:
        print_json(summary)
        return 0
    print(f"{args.dir}: {summary['runs']} runs: " + ", ".join(
        f"{n} {o}" for o, n in summary["outcomes"].items() if n))
    print(f"{'link':8} {'dir':>5}  {'recovered (N s)':32} {'largest':>7} {'bound':>6} "
          f"{'ratio':>5} {'breaks':>6}")
    for r in summary["table"]:
        rec = ",".join(f"{x:g}" for x in r["recovered_Ns"]) or "-"
        print(f"{r['link']:8} {r['direction_deg']:5g}  {rec:32} {r['largest_recovered_Ns']:7g} "
              f"{r['bound_Ns']:6g} {r['ratio']:5.2f} {r['violations']:6d}"
              + (f"  below: {'; '.join(r['failed_below'])}" if r["failed_below"] else ""))
    c = summary["checks"]
    print(f"feasible runs recovered: {summary['feasible_recovered']} of "
          f"{summary['feasible_runs']} ({100 * summary['recovered_share_of_feasible']:.1f} %); "
          f"monotonicity breaks: {summary['violations']}; smallest largest/bound: "
          f"{summary['min_bound_ratio']:.2f}")
    print("checks: " + ", ".join(f"{k} {'ok' if v else 'MISS'}" for k, v in c.items()))
    if "agreement" in summary:
        a = summary["agreement"]
        print(f"agreement with {args.against}: {a['agree']} of {a['points']} "
              f"({100 * a['share']:.1f} %)")
        for p in a["per_posture"]:
            if p["initial_com_ahead_m"] == p["initial_com_ahead_m"]:  # a posture factor
                print(f"  COM {1000 * p['initial_com_ahead_m']:g} mm ahead: {p['agree']} of "
                      f"{p['points']} ({100 * p['share']:.1f} %)")
    return 0


def _grid(folder: str, key: str):
    """The results of a push-grid study folder (refused: not a results folder, no runs)."""
    from pushrec_cosim.errors import StudySpecError
    from pushrec_cosim.report.data import read_results

    df = read_results(folder).runs  # refuses a missing, foreign or empty folder
    need = ("scenario.push.direction_deg", "scenario.push.magnitude")
    if any(c not in df for c in need):
        raise StudySpecError("has no finished runs of a push grid (direction and magnitude "
                             "factors)", file=folder, key=key,
                             fix="run studies/benchmarks/push_grid.toml into it")
    return df
