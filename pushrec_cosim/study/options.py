"""The run function's options, resolved once by the parent process and sent with each run.

Workers read no behaviour-changing environment variable: a Dask worker on another machine
does not see the client's. The default run function (``pushrec_cosim.run:run``) takes
``backend`` (``$PUSHREC_BACKEND``: ``fmu`` or ``inprocess``) and ``fmu_dir``
(``$PUSHREC_FMU_DIR``: a folder holding Plant.fmu, Controller.fmu and Planner.fmu; empty or
unset: built once into a cache). Both are checked here (exit 2 on a bad value) and travel
with every run to ``run_fn(run, **options)``; other run functions get no options.

The backend does not enter the run key: the backends are required to give the same
trajectories (``tests/cosim/test_equality.py``), and a key names what is computed, not
how. Each result records the options it was made with (``options`` in its metadata).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pushrec_cosim.errors import StudySpecError

#: The run function that takes options.
DEFAULT_RUN_FN = "pushrec_cosim.run:run"
BACKENDS = ("fmu", "inprocess")
FMU_FILES = ("Plant.fmu", "Controller.fmu", "Planner.fmu")


def run_options(run_fn: str, env: Mapping[str, str] | None = None, *,
                backend: str | None = None, fmu_dir: str | os.PathLike | None = None
                ) -> dict[str, Any]:
    """The options of ``run_fn``: the given values, else the environment's, checked."""
    if run_fn != DEFAULT_RUN_FN:
        return {}
    env = os.environ if env is None else env
    key_b = "--backend" if backend else "PUSHREC_BACKEND"
    b = backend or env.get("PUSHREC_BACKEND") or "fmu"
    if b not in BACKENDS:
        raise StudySpecError(f"unknown backend {b!r}", key=key_b,
                             fix="use " + " or ".join(BACKENDS))
    key_d = "--fmu-dir" if fmu_dir else "PUSHREC_FMU_DIR"
    d = str(fmu_dir) if fmu_dir else (env.get("PUSHREC_FMU_DIR") or "").strip()
    return {"backend": b, "fmu_dir": check_fmu_dir(d, key_d) if d and b == "fmu" else None}


def check_fmu_dir(folder: str, key: str) -> str:
    """The absolute path of a folder holding the three FMUs (StudySpecError if not)."""
    p = Path(folder).expanduser().absolute()
    if not p.is_dir():
        raise StudySpecError(f"{p} is not a folder", key=key,
                             fix="give the folder of `pushrec fmu build --out DIR`, or leave "
                                 "it unset to build the FMUs once into a cache")
    missing = [f for f in FMU_FILES if not (p / f).is_file()]
    if missing:
        raise StudySpecError(f"{', '.join(missing)} not found in {p}", key=key,
                             fix="build them with `pushrec fmu build --out DIR`, or leave "
                                 "it unset to build the FMUs once into a cache")
    return str(p)
