"""PushRecovery.ssp (SSP 1.0): the three FMUs, their connections, parameters, step.

The archive holds ``SystemStructure.ssd`` and ``resources/{Plant,Controller,Planner}.fmu``.
Each component gets a ParameterBinding with its ``run_json`` (the default run, the same
for all three). The stop time is in ``DefaultExperiment``; SSP 1.0 has no attribute for
the communication step, so it is given in the OSP annotation libcosim reads
(``osp:FixedStepAlgorithm baseStepSize``, s).

The communication step of the SSP is :func:`communication_step`: the plant's physics step
(0.001 s), a whole fraction of the controller period. The Controller FMU computes new
torques only at multiples of its period and holds them in between, so an external master,
a Jacobi one in particular, delays the loop by one communication step instead of one
controller period (:mod:`.libcosim`). The FMPy master (:mod:`.master`) does not read the
SSP: it steps at the controller period.

Connections: every input of the three FMUs is connected (:func:`unconnected_inputs`)
except the Planner's ``stopped``, which a master may set from its run monitor (left alone
it stays false: successive support changes are then not cancelled by a full stop).
"""

from __future__ import annotations

import os
import zipfile
from pathlib import Path
from typing import TYPE_CHECKING
from xml.etree import ElementTree as ET

from pushrec_cosim.cosim.interface import UNITS, connections
from pushrec_cosim.errors import StudySpecError

if TYPE_CHECKING:
    from pushrec_cosim.config.run import ResolvedRun

NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
      "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations"}
for _p, _u in NS.items():
    ET.register_namespace(_p, _u)


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


#: Inputs no connection feeds (a master may set them).
MASTER_INPUTS = (("Planner", "stopped"),)


def communication_step(run: ResolvedRun) -> float:
    """The SSP's communication step for ``run``, s: the physics step.

    It divides the controller period (checked when the run is resolved).
    """
    return run.plant.time_step


def unconnected_inputs() -> list[tuple[str, str]]:
    """(unit, input) pairs that no connection feeds: :data:`MASTER_INPUTS` only."""
    fed = {(dst, inp) for _, _, dst, inp in connections()}
    return [(u, n) for u, variables in UNITS.items() for v in variables
            if v.causality == "input" for n in v.names if (u, n) not in fed]


def system_structure(run_json: str, step_s: float | None = None) -> ET.Element:
    """The SSD of ``run_json``.

    ``step_s``: the communication step, s (default :func:`communication_step`).
    """
    from pushrec_cosim.config.run import ResolvedRun

    run = ResolvedRun.from_json(run_json)
    step_s = communication_step(run) if step_s is None else float(step_s)
    period = run.method.controller_period
    if abs(period / step_s - round(period / step_s)) > 1e-6 or step_s > period * (1 + 1e-9):
        raise ValueError(f"communication step {step_s} s must divide the controller period "
                         f"{period} s")
    root = ET.Element(_q("ssd", "SystemStructureDescription"),
                      {"version": "1.0", "name": "PushRecovery"})
    system = ET.SubElement(root, _q("ssd", "System"), name="PushRecovery",
                           description="push recovery: planner, controller, plant (Fig. 5)")
    elements = ET.SubElement(system, _q("ssd", "Elements"))
    for unit, variables in UNITS.items():
        comp = ET.SubElement(elements, _q("ssd", "Component"), {
            "name": unit, "type": "application/x-fmu-sharedlibrary",
            "source": f"resources/{unit}.fmu"})
        conns = ET.SubElement(comp, _q("ssd", "Connectors"))
        for var in variables:
            if var.causality == "local":  # a String for the log: no connector
                continue
            kind = {"parameter": "parameter", "input": "input", "output": "output"}[
                var.causality]
            for i, name in enumerate(var.names):
                if (unit, name) in MASTER_INPUTS:
                    # no connector for the master's own input: FMPy's SSP simulator (0.3)
                    # wires an unconnected input connector to the previous input's source
                    continue
                c = ET.SubElement(conns, _q("ssd", "Connector"), name=name, kind=kind)
                t = ET.SubElement(c, _q("ssc", var.type))
                if var.type == "Real" and var.unit_of(i):
                    t.set("unit", var.unit_of(i))
        bindings = ET.SubElement(comp, _q("ssd", "ParameterBindings"))
        values = ET.SubElement(ET.SubElement(bindings, _q("ssd", "ParameterBinding")),
                               _q("ssd", "ParameterValues"))
        pset = ET.SubElement(values, _q("ssv", "ParameterSet"), version="1.0",
                             name=f"{unit}-parameters")
        params = ET.SubElement(pset, _q("ssv", "Parameters"))
        p = ET.SubElement(params, _q("ssv", "Parameter"), name="run_json")
        ET.SubElement(p, _q("ssv", "String"), value=run_json)
    cons = ET.SubElement(system, _q("ssd", "Connections"))
    for src, out, dst, inp in connections():
        ET.SubElement(cons, _q("ssd", "Connection"), startElement=src, startConnector=out,
                      endElement=dst, endConnector=inp)
    de = ET.SubElement(root, _q("ssd", "DefaultExperiment"), startTime="0.0",
                       stopTime=repr(run.scenario.duration))
    ann = ET.SubElement(ET.SubElement(de, _q("ssd", "Annotations")), _q("ssc", "Annotation"),
                        type="com.opensimulationplatform")
    ET.SubElement(ET.SubElement(ann, _q("osp", "Algorithm")), _q("osp", "FixedStepAlgorithm"),
                  baseStepSize=repr(step_s))
    ET.indent(root)
    return root


def write_ssp(path: Path, fmus: dict[str, Path], run_json: str,
              step_s: float | None = None) -> Path:
    """Write the archive atomically; ``fmus`` maps each unit to its .fmu."""
    path = Path(path)
    ssd = ET.tostring(system_structure(run_json, step_s), encoding="UTF-8",
                      xml_declaration=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("SystemStructure.ssd", ssd)
            for unit in UNITS:
                z.write(fmus[unit], f"resources/{unit}.fmu")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def read_ssd(ssp_dir: Path) -> tuple[str, float]:
    """(bound ``run_json``, communication step in s) of an unpacked SSP's SystemStructure.ssd."""
    path = Path(ssp_dir) / "SystemStructure.ssd"
    root = ET.parse(path).getroot()
    binding = root.find(f".//{_q('ssv', 'String')}")
    algo = root.find(f".//{_q('osp', 'FixedStepAlgorithm')}")
    run_json = None if binding is None else binding.get("value")
    step = None if algo is None else algo.get("baseStepSize")
    if run_json is None or step is None:
        missing = "a run_json ParameterBinding" if run_json is None else \
            "an osp:FixedStepAlgorithm baseStepSize"
        raise StudySpecError(f"{path} has no {missing}", file=str(path),
                             fix="rebuild the SSP with `pushrec fmu build`")
    return run_json, float(step)
