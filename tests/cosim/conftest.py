import pytest


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    """The three FMUs and the SSP, built once per test session."""
    from pushrec_cosim.cosim.fmu_build import build_all

    out = tmp_path_factory.mktemp("fmus")
    build_all(out)
    return out

