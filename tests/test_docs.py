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
