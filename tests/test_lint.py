"""The Python code keeps the style configured in pyproject.toml (ruff: pyflakes, pycodestyle
with 140 columns, import order)."""

import shutil
import subprocess
import sys
from pathlib import Path


def test_ruff_finds_nothing():
    ruff = shutil.which("ruff") or str(Path(sys.executable).with_name("ruff"))
    root = Path(__file__).resolve().parents[1]
    result = subprocess.run([ruff, "check", "--no-cache", str(root)], capture_output=True, text=True, cwd=root)
    assert result.returncode == 0, result.stdout + result.stderr


def test_every_relative_link_of_the_readme_and_changelog_resolves():
    """The pages outside the docs site (whose links its strict build checks, tests/test_docs.py)."""
    import re

    root = Path(__file__).resolve().parents[1]
    missing = []
    for page in [root / "README.md", root / "CHANGELOG.md"]:
        for target in re.findall(r"\]\(([^)#\s]+)", page.read_text()):
            if not target.startswith(("http://", "https://")) and not (page.parent / target).exists():
                missing.append(f"{page.relative_to(root)} -> {target}")
    assert not missing, missing
