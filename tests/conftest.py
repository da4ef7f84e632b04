"""Shared fixtures of the Python tests."""

import os

import pytest
from hypothesis import HealthCheck, settings

# check_env opens every render mode, "human" too: windows go to SDL's headless drivers
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import butterfly_gym as bg

# tests without their own settings: a few hundred examples in CI, 10,000 when asked for
# (HYPOTHESIS_PROFILE=thorough python -m pytest tests/test_bad_input_property.py)
settings.register_profile("default", max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("thorough", max_examples=10_000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


@pytest.fixture
def sim() -> bg.Simulator:
    """A simulator with default parameters on the default butterfly plate."""
    return bg.Simulator()
