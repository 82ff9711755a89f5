"""Shared fixtures: the built FMU and a raw FMI driver that records the log."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from fmi_driver import RawFMU  # noqa: E402

from deasim.resources import default_fmu_path  # noqa: E402


@pytest.fixture(scope="session")
def fmu_path() -> Path:
    path = default_fmu_path()
    assert path.exists(), f"{path} is missing: ./build.sh builds it before the tests"
    return path


@pytest.fixture(scope="session")
def load_fmu_path() -> Path:
    """ConstantForceDEA_Load.fmu ($DEASIM_LOAD_FMU, or the packaged one)."""
    from deasim.resources import LOAD_MODEL, fmu_path as find

    return find(model=LOAD_MODEL)


@pytest.fixture
def raw(fmu_path: Path):
    fmu = RawFMU(fmu_path)
    yield fmu
    fmu.free()
