"""Build Plant.fmu, Controller.fmu and Planner.fmu (pythonfmu) and PushRecovery.ssp.

Each FMU bundles, in its ``resources/`` folder: its adapter script (``fmus/<unit>/``, a
module name unique among the three), the adapters' one bootstrap
(``fmus/pushrec_fmu_bootstrap.py``: the bundled package first on ``sys.path``), the whole
``pushrec_cosim`` package, the shipped environments (``studies/environments``),
``default_run.json`` (the start value of ``run_json``: the Table III run unless another is
given), ``default_inputs.json`` (the inputs' start values, :func:`default_inputs`) and
``requirements.txt`` (the third-party packages that FMU imports, :data:`NEEDS`).

The binary ``binaries/linux64/<unit>.so`` is ``fmus/fmi2_shim.c``, compiled here with the
system C compiler: it forwards every fmi2 call to pythonfmu's library (shipped beside it as
``<unit>_pythonfmu.so``) and makes process exit safe in any host (docs/fmu.md). pythonfmu's
modelDescription is post-processed (the zip is rewritten): per-element descriptions and
units, ``UnitDefinitions``, ``ModelStructure`` with ``dependencies`` (:func:`_structure`),
the default run's ``DefaultExperiment``, the requirements in ``description``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import tomllib
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from pushrec_cosim.config.paths import cache_dir
from pushrec_cosim.cosim.interface import UNITS, element_labels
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
SHIM_SRC = FMUS_SRC / "fmi2_shim.c"
SCRIPTS = {"Plant": "plant/pushrec_plant_fmu.py",
           "Controller": "controller/pushrec_controller_fmu.py",
           "Planner": "planner/pushrec_planner_fmu.py"}

#: The third-party distributions each FMU imports (pins from pyproject.toml). Checked by
#: tests/cosim/test_lean.py (what a simulated FMU imports; one FMU alone in a new venv).
NEEDS: dict[str, tuple[str, ...]] = {
    "Plant": ("numpy", "scipy", "pydantic", "pybullet", "pin", "cmeel-urdfdom",
              "cmeel-tinyxml2", "pythonfmu"),
    "Controller": ("numpy", "scipy", "pydantic", "pin", "cmeel-urdfdom", "cmeel-tinyxml2",
                   "daqp", "pythonfmu"),
    "Planner": ("numpy", "scipy", "pydantic", "pin", "cmeel-urdfdom", "cmeel-tinyxml2",
                "casadi", "clarabel", "daqp", "pythonfmu"),
}


def sources_digest() -> str:
    """sha256[:16] of everything an FMU bundles (to cache built FMUs)."""
    import pythonfmu

    from pushrec_cosim.config.versions import tree_digest

    return tree_digest([PACKAGE_DIR, FMUS_SRC, ENVIRONMENTS_SRC, DEFAULT_STUDY,
                        REPO_DIR / "pyproject.toml"], REPO_DIR,
                       seed=pythonfmu.__version__.encode())[:16]


def default_run_json() -> str:
    """The run the FMUs embed by default: the base run of ``studies/paper/table3.toml``."""
    from pushrec_cosim.study import load_study

    return load_study(DEFAULT_STUDY).base_run().to_json()


def default_inputs(run_json: str) -> dict[str, dict[str, object]]:
    """Start values of the Controller's and the Planner's inputs: the quiet stance.

    The state the Plant starts from for ``run_json`` (q, COM, zero velocity), both soles in
    contact, each carrying half the weight, both contacts established: alone, with these
    defaults, the Controller holds the stance and the Planner plans nothing.
    """
    import pinocchio as pin

    from pushrec_cosim.config.constants import GRAVITY_MPS2
    from pushrec_cosim.config.run import ResolvedRun
    from pushrec_cosim.config.settings import FEET
    from pushrec_cosim.cosim.interface import SOLES
    from pushrec_cosim.model.pinocchio_model import load_pinocchio
    from pushrec_cosim.model.posture import initial_configuration
    from pushrec_cosim.model.vh import build_vh

    run = ResolvedRun.from_json(run_json)
    vh = build_vh()
    q = initial_configuration(vh, run.scenario.initial_posture, run.scenario.initial_com_ahead_m)
    model, data = load_pinocchio(vh)
    com = pin.centerOfMass(model, data, q)
    stance: dict[str, object] = {"q": q.tolist(), "v": [0.0] * model.nv}
    for s in SOLES:
        stance[f"{s}_contact"] = s in FEET   # standing: the soles touch, the hands do not
    planner = {"q": q.tolist(), "com": com.tolist(), "com_vel": [0.0, 0.0, 0.0],
               **{k: v for k, v in stance.items() if k.endswith("_contact")}}
    for s in SOLES:
        planner[f"{s}_fz"] = vh.mass_kg * GRAVITY_MPS2 / len(FEET) if s in FEET else 0.0
        planner[f"{s}_established"] = s in FEET
    return {"Controller": stance, "Planner": planner, "Plant": {}}


def requirements(unit: str) -> list[str]:
    """``unit``'s requirement lines (:data:`NEEDS` with the pins of pyproject.toml)."""
    specs: dict[str, str] = {}
    pyproject = REPO_DIR / "pyproject.toml"
    if pyproject.is_file():
        for line in tomllib.loads(pyproject.read_text())["project"]["dependencies"]:
            name = line.split(";")[0]
            for sep in "<>=!~ [":
                name = name.split(sep)[0]
            specs[name.strip().lower()] = line
    return [specs.get(n, n) for n in NEEDS[unit]]


def compile_shim(out_dir: Path) -> Path:
    """Compile ``fmus/fmi2_shim.c`` into ``<out_dir>/.fmi2_shim.so`` (system C compiler)."""
    import sysconfig

    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        raise StudySpecError("no C compiler found to build the FMU binaries", key="CC",
                             fix="install one (Debian: apt-get install gcc) or set CC")
    soname = sysconfig.get_config_var("INSTSONAME") or "libpython3.11.so.1.0"
    out_dir.mkdir(parents=True, exist_ok=True)
    out = out_dir / ".fmi2_shim.so"
    cmd = [cc, "-O2", "-Wall", "-fPIC", "-shared", "-fvisibility=hidden",
           f'-DPUSHREC_LIBPYTHON_SONAME="{soname}"', "-o", str(out), str(SHIM_SRC),
           "-ldl", "-lpthread"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise StudySpecError(f"{cc} failed on {SHIM_SRC}: {p.stderr.strip()[-500:]}",
                             key="CC", fix="use gcc or clang for Linux x86-64 (set CC)")
    return out


def build_fmu(unit: str, out_dir: Path, run_json: str, shim: Path | None = None,
              inputs: dict[str, object] | None = None) -> Path:
    """Build ``<out_dir>/<unit>.fmu`` and post-process it.

    ``shim``: the compiled binary (:func:`compile_shim`); ``inputs``: the start values of
    the unit's inputs (:func:`default_inputs`).
    """
    import json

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
        (stage / "requirements.txt").write_text("\n".join(requirements(unit)) + "\n")
        if inputs is None:
            inputs = default_inputs(run_json)[unit]
        (stage / "default_inputs.json").write_text(json.dumps(inputs))
        shutil.copytree(ENVIRONMENTS_SRC, stage / "studies" / "environments")
        pkg = stage / "pushrec_cosim"
        shutil.copytree(PACKAGE_DIR, pkg, ignore=shutil.ignore_patterns("__pycache__"))
        dest = out_dir / f"{unit}.fmu"
        try:
            built = FmuBuilder.build_FMU(stage / script.name, dest=dest,
                                         project_files=[pkg, stage / BOOTSTRAP.name,
                                                        stage / "default_run.json",
                                                        stage / "requirements.txt",
                                                        stage / "default_inputs.json",
                                                        stage / "studies"],
                                         canHandleVariableCommunicationStepSize=False)
        finally:  # pythonfmu imported the staged script: forget it
            sys.modules.pop(script.stem, None)
            boot = sys.modules.pop(BOOTSTRAP.stem, None)
            for folder in {str(stage), getattr(boot, "RESOURCES", str(stage))}:
                while folder in sys.path:
                    sys.path.remove(folder)
    _postprocess(Path(built), unit, run_json, shim or compile_shim(out_dir))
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
    return {"modelDescription.xml", f"binaries/linux64/{unit}.so",
            f"binaries/linux64/{unit}_pythonfmu.so"} <= names


def _descriptions(unit: str) -> dict[str, tuple[str, str]]:
    """FMI name -> (description, unit) of every variable of ``unit``."""
    from pushrec_cosim.model.vh import build_vh

    joints = build_vh().joint_names
    out: dict[str, tuple[str, str]] = {}
    for var in UNITS[unit]:
        labels = element_labels(var, joints) if var.size else [""]
        for i, name in enumerate(var.names):
            u = var.unit_of(i) if var.type == "Real" else ""
            text = f"{var.description.split(':')[0]}: {labels[i]}" if var.size else var.description
            out[name] = (f"{text} [{u}]" if u and u != "1" else text, u)
    return out


def _structure(unit: str, variables: list[ET.Element]) -> ET.Element:
    """``ModelStructure``: Outputs and InitialUnknowns with their ``dependencies``.

    The Plant's outputs are its state after the step: they depend on no input (a master
    sees no algebraic loop through ``tau``). The Controller's and the Planner's outputs are
    computed in doStep from their inputs: each depends on every input.
    """
    outputs, inputs = [], []
    for index, sv in enumerate(variables, start=1):
        if sv.get("causality") == "output":
            outputs.append(index)
        elif sv.get("causality") == "input":
            inputs.append(index)
    deps = "" if unit == "Plant" else " ".join(map(str, inputs))
    ms = ET.Element("ModelStructure")
    if outputs:
        o = ET.SubElement(ms, "Outputs")
        iu = ET.SubElement(ms, "InitialUnknowns")
        for i in outputs:
            ET.SubElement(o, "Unknown", index=str(i), dependencies=deps)
            ET.SubElement(iu, "Unknown", index=str(i))  # on all knowns (conservative)
    return ms


def _postprocess(path: Path, unit: str, run_json: str, shim: Path) -> None:
    from pushrec_cosim.config.run import ResolvedRun

    with zipfile.ZipFile(path) as z:
        entries = {i.filename: z.read(i.filename) for i in z.infolist()}
    binary = f"binaries/linux64/{unit}.so"
    if binary not in entries:
        raise StudySpecError(f"{path} has no {binary}", key=unit,
                             fix="reinstall pythonfmu (its export library is missing)")
    # Linux only: pythonfmu's library behind the shim; no other platform's binary
    entries = {n: d for n, d in entries.items()
               if not n.startswith("binaries/") or n == binary}
    entries[f"binaries/linux64/{unit}_pythonfmu.so"] = entries[binary]
    entries[binary] = shim.read_bytes()
    root = ET.fromstring(entries["modelDescription.xml"])
    described = _descriptions(unit)
    used: list[str] = []
    model_variables = root.find("ModelVariables")
    if model_variables is None:
        raise StudySpecError(f"{path} has no ModelVariables in its modelDescription", key=unit,
                             fix="reinstall pythonfmu (its FMU builder wrote an incomplete file)")
    for sv in model_variables:
        text, unit_name = described.get(sv.get("name", ""), ("", ""))
        if text:
            sv.set("description", text)
        real = sv.find("Real")
        if real is not None and unit_name:
            real.set("unit", unit_name)
            if unit_name not in used:
                used.append(unit_name)
    reqs = requirements(unit)
    root.set("description", f"{root.get('description', unit)}. Python "
             f"{sys.version_info.major}.{sys.version_info.minor}, Linux x86-64; requires "
             f"(resources/requirements.txt): {', '.join(reqs)}")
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
    root.append(_structure(unit, list(model_variables)))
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
    shim = compile_shim(out_dir)
    try:
        inputs = default_inputs(run_json)
        paths = {u: build_fmu(u, out_dir, run_json, shim, inputs[u]) for u in SCRIPTS}
    finally:
        shim.unlink(missing_ok=True)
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
