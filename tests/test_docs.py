"""The docs site builds with no broken link or anchor, its generated environment page is the env's
docstring as it is now, and the README stays short."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README_LINES = 250


def _pages_module():
    spec = importlib.util.spec_from_file_location("site_pages", ROOT / "docs" / "site_hooks" / "pages.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_site_builds_strictly(tmp_path):
    done = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "site" / "changelog" / "index.html").exists(), "the changelog page is generated"


def test_the_environment_page_is_the_docstring_as_it_is():
    pages = _pages_module()
    assert pages.ENVIRONMENT_PAGE.read_text() == pages.environment_page(), (
        "docs/environment.md is stale: run python docs/site_hooks/pages.py")


def test_the_readme_stays_a_short_user_document():
    assert len((ROOT / "README.md").read_text().splitlines()) <= README_LINES


def _stated(text: str, name: str) -> float:
    """The number the docstring gives right after ````name```` (and its ``[unit]``, if any)."""
    import re

    found = re.search(rf"``{name}``(?: \[[^\]]*\])? (-?[0-9]+(?:\.[0-9]+)?(?:e-?[0-9]+)?)", text)
    assert found, f"the env docstring states no default for {name}"
    return float(found.group(1))


def test_the_env_docstring_states_the_cores_defaults_and_ranges():
    import inspect

    from butterfly_gym import MAX_EPISODE_STEPS, TASK_DEFAULTS
    from butterfly_gym._native import ROBOT_RANGES
    from butterfly_gym.envs import ButterflyRollEnv

    text = " ".join(inspect.cleandoc(ButterflyRollEnv.__doc__).split())
    for name, value in TASK_DEFAULTS.items():
        assert _stated(text, name) == value, name
    steps = int(TASK_DEFAULTS["control_period"] * MAX_EPISODE_STEPS)
    assert f"the time limit, {MAX_EPISODE_STEPS} steps = {steps} s by default" in text
    for name in ("camera_latency", "camera_rate", "camera_noise"):
        low, high = ROBOT_RANGES[name]
        assert f"``{name}`` [{low:g}, {high:g}]" in text, name
    low, high = ROBOT_RANGES["frame_inertia"]
    assert f"frame inertia {low:.1e} to {high:.1e} kg m^2".replace("e-0", "e-") in text
    for label, name, unit in (("friction", "friction_static", ""), ("restitution", "restitution", ""),
                              ("frame Coulomb friction", "frame_coulomb", " N m"), ("latency", "latency", " steps")):
        low, high = ROBOT_RANGES[name]
        assert f"{label} {low:g} to {high:g}{unit}" in text, name
