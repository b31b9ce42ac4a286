import pytest
from helpers.fake_run import fake_paper_results
from report.util import PAPER, make_results


@pytest.fixture(scope="module")
def paper_like(tmp_path_factory):
    """Results of Tables III and IV made by the stand-in run function ``stand_in``."""
    mp = pytest.MonkeyPatch()
    root = tmp_path_factory.mktemp("paper_like")
    try:
        dirs = [make_results(PAPER / f"table{n}.toml", root / f"t{n}", "report.runfns:stand_in",
                             mp) for n in (3, 4)]
    finally:
        mp.undo()
    return dirs


@pytest.fixture(scope="module")
def impulse_standin(tmp_path_factory):
    """The impulse sweep run by the stand-in point mass (120 fast runs)."""
    mp = pytest.MonkeyPatch()
    out = tmp_path_factory.mktemp("impulse") / "imp"
    try:
        make_results(PAPER.parent / "sweeps" / "impulse.toml", out,
                     "pushrec_cosim.study.standin:run", mp)
    finally:
        mp.undo()
    return out


@pytest.fixture(scope="session")
def fake_table3(tmp_path_factory):
    """Table III for 0.9 s, closed loop on the fake plant (the VH held standing)."""
    return fake_paper_results(tmp_path_factory.mktemp("fake_t3"), 3)
