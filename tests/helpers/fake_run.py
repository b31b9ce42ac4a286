"""A paper study run for a short time on the fake plant (the VH held standing), for tests
of what reads stored results (replay, export)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from helpers.paper import study_file

from pushrec_cosim.study import load_study, run_study


def fake_paper_results(root: Path, table: int, duration_s: float = 0.9) -> Path:
    """Run ``studies/paper/table<table>.toml`` for ``duration_s`` with the closed loop on
    the fake plant into ``root / "r"``; return that results folder."""
    study = root / f"t{table}.toml"
    study.write_text(re.sub(r"(?m)^duration = [0-9.]+", f"duration = {duration_s}",
                            study_file(table).read_text(), count=1))
    mp = pytest.MonkeyPatch()
    mp.setenv("PUSHREC_RUN_FN", "study.runfns:fake_loop")
    try:
        run_study(load_study(study), root / "r", progress=False)
    finally:
        mp.undo()
    return root / "r"
