import pytest

from pushrec_cosim.model.environment import load_environment


@pytest.fixture(scope="session")
def env1():
    return load_environment("env1")


@pytest.fixture(scope="session")
def env2():
    return load_environment("env2")
