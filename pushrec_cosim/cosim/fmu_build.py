"""Build Plant.fmu, Controller.fmu and Planner.fmu (pythonfmu) and PushRecovery.ssp.

Each FMU bundles, in its ``resources/`` folder: its adapter script (``fmus/<unit>/``, a
module name unique among the three), the adapters' one bootstrap
(``fmus/pushrec_fmu_bootstrap.py``: the bundled package first on ``sys.path``), the whole
``pushrec_cosim`` package, the shipped environments (``studies/environments``, for the
``environment`` parameter) and ``default_run.json`` (the start value of ``run_json``: the
Table III run unless another is given). The importing Python needs only the third-party
packages (numpy, scipy, pinocchio, pybullet, ...).

pythonfmu's modelDescription is post-processed (the zip is rewritten):

* ``ModelStructure`` gets ``InitialUnknowns`` (all outputs: their initial is
  ``calculated``), without which ``fmpy validate`` fails;
* every Real gets its ``unit`` and ``UnitDefinitions`` lists the units with SI base units;
* ``DefaultExperiment`` gets the default run's duration and controller period.
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from pushrec_cosim.config.paths import cache_dir
from pushrec_cosim.cosim.interface import UNITS
from pushrec_cosim.errors import StudySpecError

PACKAGE_DIR = Path(__file__).resolve().parents[1]
REPO_DIR = PACKAGE_DIR.parent
FMUS_SRC = REPO_DIR / "fmus"
ENVIRONMENTS_SRC = REPO_DIR / "studies" / "environments"
DEFAULT_STUDY = REPO_DIR / "studies" / "paper" / "table3.toml"

#: unit name -> SI base-unit exponents (FMI 2.0 BaseUnit attributes).
BASE_UNITS: dict[str, dict[str, int]] = {
    "m": {"m": 1}, "m/s": {"m": 1, "s": -1}, "rad": {"rad": 1}, "rad/s": {"rad": 1, "s": -1},
    "N": {"kg": 1, "m": 1, "s": -2}, "N.m": {"kg": 1, "m": 2, "s": -2},
    "J": {"kg": 1, "m": 2, "s": -2}, "s": {"s": 1}, "1": {}, "1/s": {"s": -1},
    "1/s2": {"s": -2},
}
BOOTSTRAP = FMUS_SRC / "pushrec_fmu_bootstrap.py"
SCRIPTS = {"Plant": "plant/pushrec_plant_fmu.py",
           "Controller": "controller/pushrec_controller_fmu.py",
           "Planner": "planner/pushrec_planner_fmu.py"}


def sources_digest() -> str:
    """sha256[:16] of everything an FMU bundles (to cache built FMUs)."""
    import pythonfmu

    from pushrec_cosim.config.versions import tree_digest

    return tree_digest([PACKAGE_DIR, FMUS_SRC, ENVIRONMENTS_SRC, DEFAULT_STUDY], REPO_DIR,
                       seed=pythonfmu.__version__.encode())[:16]


def default_run_json() -> str:
    """The run the FMUs embed by default: the base run of ``studies/paper/table3.toml``."""
    from pushrec_cosim.study import load_study

    return load_study(DEFAULT_STUDY).base_run().to_json()


def build_fmu(unit: str, out_dir: Path, run_json: str) -> Path:
    """Build ``<out_dir>/<unit>.fmu`` and post-process its modelDescription."""
    from pythonfmu import FmuBuilder

    script = FMUS_SRC / SCRIPTS[unit]
    if not script.is_file():
        raise StudySpecError(f"FMU adapter {script} not found", key=unit,
                             fix="run from a checkout of pushrec-cosim (fmus/ is not installed)")
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"pushrec_fmu_{unit}_") as tmp:
        stage = Path(tmp)
        shutil.copy2(script, stage / script.name)
        shutil.copy2(BOOTSTRAP, stage / BOOTSTRAP.name)
        (stage / "default_run.json").write_text(run_json)
        shutil.copytree(ENVIRONMENTS_SRC, stage / "studies" / "environments")
        pkg = stage / "pushrec_cosim"
        shutil.copytree(PACKAGE_DIR, pkg, ignore=shutil.ignore_patterns("__pycache__"))
        dest = out_dir / f"{unit}.fmu"
        try:
            built = FmuBuilder.build_FMU(stage / script.name, dest=dest,
                                         project_files=[pkg, stage / BOOTSTRAP.name,
                                                        stage / "default_run.json",
                                                        stage / "studies"],
                                         canHandleVariableCommunicationStepSize=True)
        finally:  # pythonfmu imported the staged script: forget it
            sys.modules.pop(script.stem, None)
            boot = sys.modules.pop(BOOTSTRAP.stem, None)
            for folder in {str(stage), getattr(boot, "RESOURCES", str(stage))}:
                while folder in sys.path:
                    sys.path.remove(folder)
    _postprocess(Path(built), unit, run_json)
    if not fmu_complete(Path(built), unit):
        raise StudySpecError(f"{built} has no binaries/linux64/{unit}.so", key=unit,
                             fix="reinstall pythonfmu (its export library is missing)")
    return Path(built)


def fmu_complete(path: Path, unit: str) -> bool:
    """True if the FMU zip holds its modelDescription and its Linux binary.

    A cache may hold FMUs built while pythonfmu was being reinstalled: they lack the binary.
    """
    try:
        with zipfile.ZipFile(path) as z:
            names = set(z.namelist())
    except (OSError, zipfile.BadZipFile):
        return False
    return {"modelDescription.xml", f"binaries/linux64/{unit}.so"} <= names


def _postprocess(path: Path, unit: str, run_json: str) -> None:
    from pushrec_cosim.config.run import ResolvedRun

    with zipfile.ZipFile(path) as z:
        entries = {i.filename: z.read(i.filename) for i in z.infolist()}
    root = ET.fromstring(entries["modelDescription.xml"])
    units = {}
    for var in UNITS[unit]:
        for i, name in enumerate(var.names):
            if var.type == "Real":
                units[name] = var.unit_of(i)
    used: list[str] = []
    outputs: list[int] = []
    model_variables = root.find("ModelVariables")
    if model_variables is None:
        raise StudySpecError(f"{path} has no ModelVariables in its modelDescription", key=unit,
                             fix="reinstall pythonfmu (its FMU builder wrote an incomplete file)")
    for index, sv in enumerate(model_variables, start=1):
        unit_name = units.get(sv.get("name", ""))
        real = sv.find("Real")
        if real is not None and unit_name:
            real.set("unit", unit_name)
            if unit_name not in used:
                used.append(unit_name)
        if sv.get("causality") == "output":
            outputs.append(index)
    # UnitDefinitions right after CoSimulation (FMI 2.0 schema order).
    ud = ET.Element("UnitDefinitions")
    for u in used:
        e = ET.SubElement(ud, "Unit", name=u)
        ET.SubElement(e, "BaseUnit", {k: str(x) for k, x in BASE_UNITS[u].items()})
    children = list(root)
    pos = [c.tag for c in children].index("CoSimulation") + 1
    root.insert(pos, ud)
    run = ResolvedRun.from_json(run_json)
    de = root.find("DefaultExperiment")
    if de is None:
        de = ET.Element("DefaultExperiment")
        root.insert([c.tag for c in root].index("ModelVariables"), de)
    de.set("startTime", "0.0")
    de.set("stopTime", repr(run.scenario.duration))
    de.set("stepSize", repr(run.method.controller_period))
    old = root.find("ModelStructure")
    if old is not None:
        root.remove(old)
    ms = ET.SubElement(root, "ModelStructure")
    if outputs:
        o = ET.SubElement(ms, "Outputs")
        iu = ET.SubElement(ms, "InitialUnknowns")
        for i in outputs:
            ET.SubElement(o, "Unknown", index=str(i))
            ET.SubElement(iu, "Unknown", index=str(i))
    ET.indent(root)
    entries["modelDescription.xml"] = ET.tostring(root, encoding="UTF-8", xml_declaration=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            for name, data in entries.items():
                z.writestr(name, data)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def build_all(out_dir: Path | str, run_json: str | None = None) -> dict[str, Path]:
    """Plant.fmu, Controller.fmu, Planner.fmu and PushRecovery.ssp in ``out_dir``."""
    from pushrec_cosim.cosim.ssp import write_ssp

    out_dir = Path(out_dir)
    run_json = run_json or default_run_json()
    paths = {u: build_fmu(u, out_dir, run_json) for u in SCRIPTS}
    paths["ssp"] = write_ssp(out_dir / "PushRecovery.ssp", paths, run_json)
    (out_dir / "SOURCES").write_text(sources_digest() + "\n")
    return paths


def validate_all(paths: dict[str, Path]) -> None:
    """Raise :class:`StudySpecError` if an FMU of ``paths`` fails ``fmpy validate``."""
    from fmpy.validation import validate_fmu

    for unit, path in paths.items():
        if unit == "ssp":
            continue
        problems = validate_fmu(str(path))
        if problems:
            raise StudySpecError(f"{unit}.fmu fails fmpy validate: {problems[0]}", key="fmu")


def ensure_fmus(fmu_dir: Path | str | None = None) -> Path:
    """A folder with the three FMUs: ``fmu_dir`` as is, or a cache built on first use.

    Without ``fmu_dir`` (or ``$PUSHREC_FMU_DIR``) the FMUs go to
    ``<tmp>/pushrec_cosim/fmus-<digest of the bundled sources>``, built once (atomically:
    a temporary folder renamed), so an edited source gets new FMUs.
    """
    fmu_dir = fmu_dir or os.environ.get("PUSHREC_FMU_DIR") or None  # empty: unset
    if fmu_dir is not None:
        return Path(fmu_dir)
    cache = cache_dir() / f"fmus-{sources_digest()}"
    if all(fmu_complete(cache / f"{u}.fmu", u) for u in SCRIPTS):
        return cache
    shutil.rmtree(cache, ignore_errors=True)  # incomplete: build it again
    cache.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=cache.parent, prefix=".fmus-"))
    try:
        build_all(tmp)
        try:
            os.replace(tmp, cache)
        except OSError:  # another process built it first
            pass
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return cache
