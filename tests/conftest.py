"""Shared fixtures of the Python tests."""

import pytest

import butterfly_gym as bg


@pytest.fixture
def sim() -> bg.Simulator:
    """A simulator with default parameters on the default butterfly plate."""
    return bg.Simulator()
