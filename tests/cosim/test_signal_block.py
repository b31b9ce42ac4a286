"""The adapters' signals in the block the FMU binary serves get/set from (signal_block.py)."""

import numpy as np
import pytest

from pushrec_cosim.cosim.fmi import FMUInstance
from pushrec_cosim.cosim.fmu_build import DEFAULT_STUDY
from pushrec_cosim.cosim.signal_block import SignalBlock, SignalValues
from pushrec_cosim.study import load_study


def test_signal_values_keep_scalars_in_the_block_and_vectors_as_views():
    block = SignalBlock(None, 4, 2)  # no FMU binary: a private block
    assert not block.shared and not block.map(np.zeros(3, int), np.zeros(3, int))
    values = SignalValues()
    values["q"] = block.real[:3]
    values.bind("e", block.real, 3, float)
    values.bind("fallen", block.ints, 0, bool)
    values.bind("code", block.ints, 1, int)
    values["text"] = "a String stays plain"
    values.store({"q": [1.0, 2.0, 3.0], "e": 4.5, "fallen": True, "code": 7, "text": "b"})
    assert block.real.tolist() == [1.0, 2.0, 3.0, 4.5] and block.ints.tolist() == [1, 7]
    assert values["e"] == 4.5 and type(values["e"]) is float
    assert values["fallen"] is True and values["code"] == 7 and values["text"] == "b"
    block.real[3] = -1.0  # what the binary writes is what the adapter reads
    assert values["e"] == -1.0 and values["q"] is not None and values["q"][0] == 1.0


@pytest.fixture(scope="module")
def controller(fmu_dir):
    u = FMUInstance("Controller", fmu_dir / "Controller.fmu")
    u.call("setupExperiment", startTime=0.0)
    u.call("enterInitializationMode")
    u.call("setString", [u.vr["run_json"]], [load_study(DEFAULT_STUDY).base_run().to_json()])
    u.call("exitInitializationMode")
    yield u
    u.close()


def test_block_and_python_paths_agree(controller):
    """A get of signals only is served by the binary; one with a parameter goes to Python.

    Both read the same values, and a set through the block is seen by the Python path.
    """
    u = controller
    signals = [u.vr[f"q[{i}]"] for i in range(1, 47)] + [u.vr["e_kcom"]]
    q = np.linspace(-0.5, 0.5, 46)
    u.call("setReal", signals[:46], q.tolist())  # inputs only: through the block
    fast = np.array(u.call("getReal", signals))
    mixed = np.array(u.call("getReal", [u.vr["w_v"], *signals]))  # a parameter
    assert fast[:46].tolist() == q.tolist()
    assert mixed[1:].tolist() == fast.tolist()


def test_block_after_reset(fmu_dir):
    """fmi2Reset makes a new Python instance: it maps a new block, the paths still agree."""
    u = FMUInstance("Controller", fmu_dir / "Controller.fmu")
    run_json = load_study(DEFAULT_STUDY).base_run().to_json()
    try:
        for _ in range(2):
            u.call("setupExperiment", startTime=0.0)
            u.call("enterInitializationMode")
            u.call("setString", [u.vr["run_json"]], [run_json])
            u.call("exitInitializationMode")
            signals = [u.vr[f"v[{i}]"] for i in range(1, 46)]
            v = np.arange(45.0)
            u.call("setReal", signals, v.tolist())
            mixed = u.call("getReal", [u.vr["w_v"], *signals])
            assert list(u.call("getReal", signals)) == v.tolist() == list(mixed[1:])
            u.call("reset")
            assert list(u.call("getReal", signals)) == [0.0] * 45  # the new instance's
    finally:
        u.close()
