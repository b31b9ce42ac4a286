import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from models import vh_or_sample  # noqa: E402


@pytest.fixture(scope="session")
def test_model():
    return vh_or_sample()
