"""Shared fixtures of the Python tests."""

import os

import pytest

# check_env opens every render mode, "human" too: windows go to SDL's headless drivers
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import butterfly_gym as bg


@pytest.fixture
def sim() -> bg.Simulator:
    """A simulator with default parameters on the default butterfly plate."""
    return bg.Simulator()
