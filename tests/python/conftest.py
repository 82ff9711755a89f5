"""Shared fixtures: the built FMU and a raw FMI driver that records the log."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from fmi_driver import RawFMU  # noqa: E402
import hypothesis_profiles  # noqa: E402,F401  (the ci or explore profile)

from deasim.runtime.resources import default_fmu_path  # noqa: E402


def pytest_configure(config) -> None:
    """deasim's own instances report what the FMU logs to the same collector."""
    import deasim.runtime.fmu
    from fmi_driver import WITHOUT_REASON, empty_reason

    logged = deasim.runtime.fmu.CoSimInstance._log3

    def checked(self, env, status, category, message):  # type: ignore[no-untyped-def]
        logged(self, env, status, category, message)
        if empty_reason(self.messages[-1][2]):
            WITHOUT_REASON.append(self.messages[-1][2])

    deasim.runtime.fmu.CoSimInstance._log3 = checked


@pytest.fixture(autouse=True)
def every_message_gives_its_reason():
    """No message the FMU logs during a test ends at a colon: each says why
    (fmi_driver.WITHOUT_REASON collects them from every driver)."""
    from fmi_driver import WITHOUT_REASON

    before = len(WITHOUT_REASON)
    yield
    new = WITHOUT_REASON[before:]
    assert not new, f"messages without their reason: {new}"


@pytest.fixture(scope="session")
def fmu_path() -> Path:
    path = default_fmu_path()
    assert path.exists(), f"{path} is missing: ./build.sh builds it before the tests"
    return path


@pytest.fixture(scope="session")
def load_fmu_path() -> Path:
    """ConstantForceDEA_Load.fmu ($DEASIM_LOAD_FMU, or the packaged one)."""
    from deasim.runtime.resources import LOAD_MODEL, fmu_path as find

    return find(model=LOAD_MODEL)


@pytest.fixture
def raw(fmu_path: Path):
    fmu = RawFMU(fmu_path)
    yield fmu
    fmu.free()


# The modules of the longest tests first (their --durations in a fresh-clone
# run), so that pytest-xdist's workers, which take the tests in this order,
# finish together instead of one waiting through a long last test.  Whole
# modules move, in their own order, so that no module-scoped fixture is set
# up twice.
LONGEST_FIRST = ("test_wheel.py", "test_film_identification.py", "test_model_exchange_global_error.py", "test_fit.py", "test_seed_claims.py", "test_frame_design.py",
                 "test_load_scenarios.py", "test_never_nan.py", "test_harness.py", "test_sweep.py", "test_examples.py")


def pytest_collection_modifyitems(session, config, items) -> None:  # type: ignore[no-untyped-def]
    def rank(item) -> int:  # type: ignore[no-untyped-def]
        name = item.nodeid.split("::", 1)[0].rsplit("/", 1)[-1]
        return LONGEST_FIRST.index(name) if name in LONGEST_FIRST else len(LONGEST_FIRST)

    items.sort(key=rank)  # stable: every module keeps its tests' order
