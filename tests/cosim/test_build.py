"""The built FMUs: fmpy validate, variables with causality/variability/unit/description."""

import zipfile
from xml.etree import ElementTree as ET

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from pushrec_cosim.cosim.interface import UNITS, connections

UNIT_NAMES = ("Plant", "Controller", "Planner")


@pytest.mark.parametrize("unit", UNIT_NAMES)
def test_fmu_passes_fmpy_validate(fmu_dir, unit):
    assert validate_fmu(str(fmu_dir / f"{unit}.fmu")) == []


@pytest.mark.parametrize("unit", UNIT_NAMES)
def test_every_variable_is_described(fmu_dir, unit):
    md = read_model_description(str(fmu_dir / f"{unit}.fmu"))
    names = {v.name for v in md.modelVariables}
    assert {n for var in UNITS[unit] for n in var.names} == names
    for v in md.modelVariables:
        assert v.causality in ("parameter", "input", "output", "local"), v.name
        assert v.variability, v.name
        assert v.description, v.name
        if v.type == "Real":
            assert v.unit, v.name
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    assert len(md.outputs) == len(outputs) == len(md.initialUnknowns)
    assert md.coSimulation.canGetAndSetFMUstate is False
    assert md.coSimulation.modelIdentifier == unit


def test_structured_vector_names(fmu_dir):
    md = read_model_description(str(fmu_dir / "Plant.fmu"))
    names = [v.name for v in md.modelVariables]
    assert "q[1]" in names and "q[46]" in names and "q[0]" not in names
    assert "tau[39]" in names and "left_foot_wrench[6]" in names


@pytest.mark.parametrize("unit", UNIT_NAMES)
def test_fmu_bundles_the_package_and_a_default_run(fmu_dir, unit):
    with zipfile.ZipFile(fmu_dir / f"{unit}.fmu") as z:
        names = set(z.namelist())
    assert "resources/pushrec_cosim/recovery/roles.py" in names
    assert "resources/pushrec_fmu_bootstrap.py" in names  # the adapters' one bootstrap
    assert "resources/studies/environments/env2.toml" in names
    assert "resources/default_run.json" in names
    assert f"binaries/linux64/{unit}.so" in names
    assert not any("__pycache__" in n for n in names)
    # Linux only: the shim and pythonfmu's library behind it, no other platform
    assert {n for n in names if n.startswith("binaries/")} == {
        f"binaries/linux64/{unit}.so", f"binaries/linux64/{unit}_pythonfmu.so"}


@pytest.mark.parametrize("unit", UNIT_NAMES)
def test_outputs_are_real_integer_or_boolean(fmu_dir, unit):
    md = read_model_description(str(fmu_dir / f"{unit}.fmu"))
    types = {v.type for v in md.modelVariables if v.causality in ("output", "input")}
    assert types <= {"Real", "Integer", "Boolean"}


@pytest.mark.parametrize("unit", UNIT_NAMES)
def test_fmus_claim_only_the_step_sizes_they_take(fmu_dir, unit):
    md = read_model_description(str(fmu_dir / f"{unit}.fmu"))
    assert md.coSimulation.canHandleVariableCommunicationStepSize is False


def test_plant_state_depends_on_no_input_controller_torques_on_its_inputs(fmu_dir):
    plant = read_model_description(str(fmu_dir / "Plant.fmu"))
    assert plant.outputs and all(u.dependencies == [] for u in plant.outputs)
    ctrl = read_model_description(str(fmu_dir / "Controller.fmu"))
    inputs = {v.name for v in ctrl.modelVariables if v.causality == "input"}
    tau1 = next(u for u in ctrl.outputs if u.variable.name == "tau[1]")
    assert {v.name for v in tau1.dependencies} == inputs


def test_elements_name_their_joint_and_unit(fmu_dir):
    md = read_model_description(str(fmu_dir / "Plant.fmu"))
    by_name = {v.name: v for v in md.modelVariables}
    assert by_name["q[8]"].description == "configuration: left_hip_flexion angle [rad]"
    assert by_name["q[8]"].unit == "rad"
    assert "torque" in by_name["tau[39]"].description and by_name["tau[39]"].unit == "N.m"
    assert by_name["left_foot_wrench[4]"].unit == "N.m"
    units = {u.name for u in md.unitDefinitions}
    assert {"m", "rad", "m/s", "N", "N.m", "s"} <= units


@pytest.mark.parametrize("unit", UNIT_NAMES)
def test_requirements_travel_with_the_fmu(fmu_dir, unit):
    from pushrec_cosim.cosim.fmu_build import requirements

    with zipfile.ZipFile(fmu_dir / f"{unit}.fmu") as z:
        lines = z.read("resources/requirements.txt").decode().split()
    assert lines == requirements(unit) and any(x.startswith("pythonfmu") for x in lines)
    md = read_model_description(str(fmu_dir / f"{unit}.fmu"))
    assert all(x in md.description for x in lines) and "Python 3.11" in md.description


def test_parameters_read_as_the_run(fmu_dir):
    md = read_model_description(str(fmu_dir / "Planner.fmu"))
    start = {v.name: v.start for v in md.modelVariables if v.causality == "parameter"}
    assert start["environment"] == "env2"  # the default run is Table III
    assert float(start["step_time"]) == 0.2 and int(start["h_pst"]) == 4


def test_ssp_has_the_system(fmu_dir):
    with zipfile.ZipFile(fmu_dir / "PushRecovery.ssp") as z:
        names = set(z.namelist())
        ssd = ET.fromstring(z.read("SystemStructure.ssd"))
    assert {"resources/Plant.fmu", "resources/Controller.fmu",
            "resources/Planner.fmu"} <= names
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription"}
    comps = ssd.findall(".//ssd:Component", ns)
    assert [c.get("name") for c in comps] == list(UNIT_NAMES)
    assert len(ssd.findall(".//ssd:Connection", ns)) == len(connections())
    assert ssd.get("version") == "1.0"
    algo = ssd.find(".//{http://opensimulationplatform.com/SSP/OSPAnnotations}"
                    "FixedStepAlgorithm")
    assert float(algo.get("baseStepSize")) == 0.001  # the physics step (see ssp.py)


def test_connections_join_existing_variables():
    for src, out, dst, inp in connections():
        outs = {n for v in UNITS[src] if v.causality == "output" for n in v.names}
        ins = {n for v in UNITS[dst] if v.causality == "input" for n in v.names}
        assert out in outs and inp in ins, (src, out, dst, inp)
