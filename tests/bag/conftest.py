"""Fixtures of the bag tests."""
import pytest

from bagtest_helpers import rerun_environment


@pytest.fixture
def rerun_env(tmp_path):
    """Environment for the rerun CLI with its config and data under ``tmp_path``."""
    return rerun_environment(tmp_path)
