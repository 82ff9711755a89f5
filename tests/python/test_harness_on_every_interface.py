"""The harness on every interface, and how it finds its FMU: Actuator(fmi=3)
equals FMI 2 bit for bit, Actuator(interface="me") (deasim's Model Exchange
master on fmpy's CVODE) reproduces Co-Simulation, the command line takes
--fmi and --interface; a missing or foreign FMU is named in the error."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from deasim import Actuator
from deasim.runtime.resources import ENV_FMU, FMUNotFound, ForeignFMU, fmu_path, packaged_fmu
from deasim.experiments.scenarios import work_cycle_profiles


def worst_fraction(a, b) -> tuple[str, float]:
    w = {n: float(np.max(np.abs(a[n] - b[n]))) / max(float(np.ptp(b[n])), 1e-300) for n in b.names}
    name = max(w, key=w.get)
    return name, w[name]


@pytest.fixture(scope="module")
def work_cycle_cs():
    motion, volts, _ = work_cycle_profiles(t_rest=0.5)
    with Actuator(tolerance=1e-10) as act:
        return motion, volts, act.run(motion, volts, dt=0.01)


def test_fmi3_co_simulation_run_equals_fmi2_bit_for_bit(work_cycle_cs):
    motion, volts, ref = work_cycle_cs
    with Actuator(fmi=3, tolerance=1e-10) as act:
        assert act.fmi_version == 3 and act.fmu_path.name.endswith("-fmi3.fmu")
        res = act.run(motion, volts, dt=0.01)
        stats = act.solver_stats()
    for n in ref.names:
        assert np.array_equal(res[n], ref[n]), n
    assert stats["steps"] > 0


@pytest.mark.parametrize("fmi", [2, 3])
def test_model_exchange_run_reproduces_co_simulation(work_cycle_cs, fmi):
    motion, volts, ref = work_cycle_cs
    with Actuator(fmi=fmi, interface="me", tolerance=1e-10) as act:
        res = act.run(motion, volts, dt=0.01)
    assert res.meta["interface"] == "me" and res.meta["fmi"] == fmi
    for n in ("time", "V_B", "x", "v", "a"):
        assert np.array_equal(res[n], ref[n]), n
    # the source current and power are small differences of the source and
    # film voltages, i_B = (V_B - q / C_DE) / R_E: Model Exchange holds the
    # charge to the solver's tolerance, and the charge's own difference,
    # divided by C_DE R_E, is what they may differ by beyond 1e-6 of range
    dq = np.abs(res["q"] - ref["q"]) / (ref["C_DE"] * 1e5)
    carried = {"i_B": dq, "P_B": dq * np.abs(ref["V_B"])}
    excess = {n: float(np.max(np.abs(res[n] - ref[n]) - 1.5 * carried.get(n, 0.0))) / max(float(np.ptp(ref[n])), 1e-300)
              for n in ref.names}
    name = max(excess, key=excess.get)
    print(f"FMI {fmi} ME against CS: worst {name} {excess[name]:.2g} of its range (beyond what the charge explains); "
          f"i_B {float(np.max(np.abs(res['i_B'] - ref['i_B'])) / np.ptp(ref['i_B'])):.2g} of its range in all")
    assert excess[name] <= 1e-6, name


def test_cli_runs_a_scenario_on_fmi3_model_exchange(tmp_path):
    out = subprocess.run([sys.executable, "-m", "deasim", "--fmi", "3", "--interface", "me", "run", "step-response",
                          "--out", str(tmp_path), "--quiet"], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "step-response.csv").stat().st_size > 0
    assert list(tmp_path.glob("step-response*.png"))


def test_a_missing_fmu_is_named_with_where_it_came_from(tmp_path, monkeypatch):
    missing = tmp_path / "nowhere.fmu"
    monkeypatch.setenv(ENV_FMU, str(missing))
    with pytest.raises(FMUNotFound, match=r"nowhere\.fmu \(from \$DEASIM_FMU\) does not exist"):
        fmu_path()
    out = subprocess.run([sys.executable, "-m", "deasim", "run", "work-cycle", "--out", str(tmp_path), "--quiet"],
                         capture_output=True, text=True, timeout=120, env=os.environ | {ENV_FMU: str(missing)})
    assert out.returncode == 2
    assert "nowhere.fmu (from $DEASIM_FMU) does not exist" in out.stderr
    assert "Traceback" not in out.stderr


def test_a_foreign_fmu_is_refused_naming_what_it_is(tmp_path):
    # an FMU of another model: ours with its model identifier renamed
    foreign = tmp_path / "Other.fmu"
    with zipfile.ZipFile(packaged_fmu(), "r") as src, zipfile.ZipFile(foreign, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                data = data.replace(b'modelIdentifier="ConstantForceDEA"', b'modelIdentifier="SomethingElse"')
            dst.writestr(item, data)
    with pytest.raises(ForeignFMU, match=r"is not a ConstantForceDEA FMU \(its modelIdentifier is SomethingElse"):
        Actuator(foreign)
    not_a_zip = tmp_path / "text.fmu"
    not_a_zip.write_text("hello")
    with pytest.raises(ForeignFMU, match="is not a readable FMU"):
        Actuator(not_a_zip)
    with pytest.raises(ForeignFMU, match="is FMI 3.0, but FMI 2 was asked for"):
        Actuator(packaged_fmu(fmi=3), fmi=2)
    out = subprocess.run([sys.executable, "-m", "deasim", "--fmu", str(foreign), "run", "work-cycle", "--out",
                          str(tmp_path), "--quiet"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 2 and "is not a ConstantForceDEA FMU" in out.stderr


def test_the_fmu_argument_and_the_environment_override_the_packaged_fmu(tmp_path, monkeypatch):
    copy = tmp_path / "mine.fmu"
    shutil.copy(packaged_fmu(), copy)
    monkeypatch.setenv(ENV_FMU, str(copy))
    assert fmu_path() == copy
    other = tmp_path / "explicit.fmu"
    shutil.copy(packaged_fmu(), other)
    assert fmu_path(other) == other
    with Actuator() as act:
        assert act.fmu_path == copy


def test_interface_is_checked():
    with pytest.raises(ValueError, match="interface = 'se': expected one of cs, me"):
        Actuator(interface="se")
    with pytest.raises(ValueError, match="fmi = 4"):
        packaged_fmu(fmi=4)
    assert Path(packaged_fmu()).exists()
