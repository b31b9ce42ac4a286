"""Helpers shared by the study tests."""

import os
import sys
from pathlib import Path

TESTS = Path(__file__).resolve().parents[1]
REPO = TESTS.parent
SWEEPS = REPO / "studies" / "sweeps"
SMALL = """
[study]
name = "small"

[scenario]
environment = "env1"
duration = 2.0

[scenario.push]
magnitude = 500.0
direction_deg = 0.0
duration = 0.1

[design]
type = "full_factorial"
factors = { "method.step_time" = [0.15, 0.2, 0.25], "scenario.push.magnitude" = [300.0, 1500.0] }
"""


def cli_env(run_fn: str, **extra: str) -> dict[str, str]:
    env = dict(os.environ)
    env["PUSHREC_RUN_FN"] = run_fn
    env["PYTHONPATH"] = os.pathsep.join([str(TESTS), env.get("PYTHONPATH", "")])
    env.update(extra)
    return env


def pushrec(*args: str) -> list[str]:
    return [sys.executable, "-m", "pushrec_cosim.cli", *args]
