import pytest
from study.util import SMALL


@pytest.fixture
def small_study(tmp_path):
    p = tmp_path / "small.toml"
    p.write_text(SMALL)
    return p


@pytest.fixture
def run_fn(monkeypatch):
    """Select a run function of tests/study/runfns.py by name."""

    def select(name: str) -> str:
        value = f"study.runfns:{name}"
        monkeypatch.setenv("PUSHREC_RUN_FN", value)
        return value

    return select
