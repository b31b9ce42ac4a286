"""``pushrec plan --env ENV --com X,Y,Z --com-vel VX,VY,VZ [--study FILE] [--json]``.

The state given is the COM state at t_BR; the output says whether a support change is
needed, with which limb, where (P on which surface) and how long each operation took.
"""

from __future__ import annotations

import argparse
import re
from typing import Any

from pushrec_cosim.cli import print_json
from pushrec_cosim.config.settings import AUTO_LIMB, LIMBS
from pushrec_cosim.errors import PlannerInfeasible, StudySpecError


def _triple(text: str) -> list[float]:
    try:
        v = [float(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z numbers, got {text!r}") from None
    if len(v) != 3:
        raise argparse.ArgumentTypeError(f"expected 3 comma-separated numbers, got {text!r}")
    return v


_NEGATIVE_NUMBERS = re.compile(r"^-\d*\.?\d+([eE][-+]?\d+)?(,[-+]?\d*\.?\d+([eE][-+]?\d+)?)*$")


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``pushrec plan`` to the sub-command parsers."""
    p = sub.add_parser("plan", help="simple-model planner: fall indicator + support change")
    # ``--com -0.02,0.08,0.86``: argparse takes an argument starting with '-' for an option
    # unless it matches the parser's negative-number pattern (by default a single number);
    # widen it to comma-separated numbers (``--com=-0.02,...`` works regardless).
    p._negative_number_matcher = _NEGATIVE_NUMBERS
    p.add_argument("--env", default=None, help="env1, env2 or an environment TOML path")
    p.add_argument("--com", type=_triple, required=True, help="COM at t_BR, m: X,Y,Z")
    p.add_argument("--com-vel", type=_triple, required=True, help="COM velocity, m/s")
    p.add_argument("--study", default=None,
                   help="study TOML: its times, reaction, limb and environment")
    p.add_argument("--limb", default=None, choices=[*LIMBS, AUTO_LIMB],
                   help="the stepping foot, a hand (a contact addition) or auto: the feet "
                        "and the hands with a surface in reach (default: the study's, else "
                        "left_foot)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """``pushrec plan``: fall indicator and support change from a COM state at t_BR."""
    from pushrec_cosim.simple_model.api import plan

    if args.env is None and args.study is None:
        raise StudySpecError("no environment given", key="--env",
                             fix="use --env env1|env2|PATH or --study FILE")
    env = args.env
    kwargs: dict[str, Any] = {}
    if args.study is not None:
        from pushrec_cosim.simple_model.timeline import TimelineConfig
        from pushrec_cosim.study import load_study

        run_spec = load_study(args.study).base_run()
        kwargs = {"config": TimelineConfig.from_run(run_spec), "limb": run_spec.method.limb}
        if env is None:
            env = run_spec.environment()
    if args.limb is not None:
        kwargs["limb"] = args.limb
    try:
        result = plan(env, args.com, args.com_vel, **kwargs)
    except PlannerInfeasible as exc:
        out = {"status": "infeasible", "reason": exc.reason, "message": str(exc),
               "support_change": True, "limb": None, "P": None, "surface": None,
               "timings": None}
        if args.json:
            print_json(out)
        else:
            print(f"no stabilising support change: {exc}")
        return 0
    out = result.to_json()
    if args.json:
        print_json(out)
        return 0
    t = result.timings
    if result.support_change:
        assert result.P is not None  # a support change has its P
        P = ", ".join(f"{x:+.3f}" for x in result.P)
        print(f"support change: {result.limb} to P = ({P}) m on {result.surface!r}, "
              f"t_BR = {result.t_BR:.3f} s, t_E = {result.t_E:.3f} s")
    else:
        print(f"no support change needed ({result.fall_indicator['reason']})")
    print(f"timings: fall indicator {t['fall_indicator_s'] * 1e3:.1f} ms, support change "
          f"{t['support_change_s'] * 1e3:.1f} ms, total {t['total_s'] * 1e3:.1f} ms")
    return 0
