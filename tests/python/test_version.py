"""The package says one version: deasim.__version__ and `deasim --version`
are the installed distribution's, which pyproject.toml defines."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import deasim

PYPROJECT = Path(__file__).resolve().parents[2] / "python" / "pyproject.toml"


def test_version_is_the_one_of_pyproject_and_the_cli_prints_it():
    declared = tomllib.loads(PYPROJECT.read_text())["project"]["version"]
    assert deasim.__version__ == declared
    out = subprocess.run([sys.executable, "-m", "deasim", "--version"], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == f"deasim {declared}"
