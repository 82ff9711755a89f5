"""A fourth model is its binding and one line in the one list (issue 30,
item 3): examples/add-a-model/ holds the project's list with one line more
and a minimal binding (a first-order lag: the eight hooks every model
writes, model_defaults.h for the rest).  The test builds that FMU with the
project's CMake, as README.md's "How to add a model or a subsystem" says,
and runs it in fmpy against its closed form."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "add-a-model"
CACHE = ROOT / "build" / "CMakeCache.txt"


def list_lines(path: Path) -> list[str]:
    return [" ".join(line.split()) for line in path.read_text().splitlines() if line.strip() and not line.startswith("#")]


def cached(name: str) -> str:
    """A setting of the project's own configured build (./build.sh)."""
    match = re.search(rf"^{name}:[A-Z]+=(.*)$", CACHE.read_text(), re.M)
    assert match, f"{name} is not in {CACHE}"
    return match.group(1)


@pytest.fixture(scope="module")
def lag_fmus(tmp_path_factory) -> Path:
    assert CACHE.exists(), "./build.sh configures build/ first"
    build = tmp_path_factory.mktemp("add-a-model")
    args = [f"-D{name}={cached(name)}" for name in ("FMI_HEADERS_DIR", "SUNDIALS_ROOT", "DEA_SUNDIALS_LICENSE")]
    configure = subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build), *args,
                                f"-DDEA_MODEL_LIST={EXAMPLE / 'models.txt'}"], capture_output=True, text=True)
    assert configure.returncode == 0, configure.stdout + configure.stderr
    made = subprocess.run(["cmake", "--build", str(build), "--target", "FirstOrderLag_fmus", "-j", "2"],
                          capture_output=True, text=True, timeout=600)
    assert made.returncode == 0, made.stdout[-4000:] + made.stderr[-4000:]
    return build


def test_the_example_list_is_the_projects_with_one_line_more():
    project, example = list_lines(ROOT / "fmu_src" / "models.txt"), list_lines(EXAMPLE / "models.txt")
    assert example[:-1] == project and example[-1] == "FirstOrderLag first_order_lag_binding"


@pytest.mark.parametrize("suffix", ["", "-fmi3"])
@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_the_minimal_binding_builds_a_valid_fmu_that_lags_as_its_closed_form(lag_fmus, suffix, fmi_type):
    fmu = lag_fmus / f"FirstOrderLag{suffix}.fmu"
    assert validate_fmu(str(fmu)) == []
    u, tau = 2.0, 0.2
    res = simulate_fmu(str(fmu), fmi_type=fmi_type, start_values={"u": u, "tau": tau}, stop_time=1.0,
                       output_interval=0.01, relative_tolerance=1e-6, output=["y"])
    exact = u * (1.0 - np.exp(-res["time"] / tau))
    # 10 rtol of the range: measured 4.3e-7 (CS, CVODE in the FMU) and 3.4e-6 (ME, fmpy's CVODE)
    assert np.max(np.abs(res["y"] - exact)) <= 10 * 1e-6 * u
