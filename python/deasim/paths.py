"""Where the FMU and the default parameters live."""

from __future__ import annotations

import os
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]


def default_fmu_path() -> Path:
    """The FMU built by ./build.sh, or $DEASIM_FMU if set."""
    env = os.environ.get("DEASIM_FMU")
    return Path(env) if env else REPO_ROOT / "build" / "ConstantForceDEA.fmu"


def default_parameters_path() -> Path:
    """parameters.json of the contract (the shared spec beside the repo, or the
    copy committed under tests/reference)."""
    for candidate in (
        REPO_ROOT.parent / "shared" / "spec" / "parameters.json",
        REPO_ROOT / "tests" / "reference" / "parameters.json",
    ):
        if candidate.exists():
            return candidate
    raise FileNotFoundError("parameters.json not found beside the repository")
