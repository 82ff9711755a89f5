"""The Actuator over fmpy, the scenarios, the CLI and the reference results."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.util import read_csv

from deasim import Actuator, FMUError, MotionProfile, VoltageProfile
from deasim.cli import main as cli_main
from deasim.runtime.resources import default_parameters_path
from deasim.experiments.reference import REFERENCE_DIR, check_all, read_reference, write_crosscheck
from deasim.experiments.scenarios import MM, SCENARIOS, band_over, work_cycle_profiles

PARAMS = default_parameters_path()


@pytest.fixture(scope="module")
def act(fmu_path):
    with Actuator(fmu_path) as a:
        yield a


def test_parameters_from_json_kwargs_and_dict(fmu_path, tmp_path):
    f = tmp_path / "p.json"
    f.write_text(json.dumps({"values": {"elec.R_E": 2e5, "frame.enabled": False}}))
    with Actuator(fmu_path, params=f, **{"prony.c1": 0.3}) as a:
        assert a.params == {"elec.R_E": 2e5, "frame.enabled": False, "prony.c1": 0.3}
        res = a.run(MotionProfile(0.02).hold(0.1), dt=0.05)
        assert np.all(res["F_s"] == 0.0)
    with Actuator(fmu_path, params={"elec.R_E": 3e5}) as a:
        assert a.parameter_value("elec.R_E") == 3e5 and a.parameter_value("elec.R_L") == 2e11
    with pytest.raises(ValueError, match=r"unknown parameter 'frame.r_cc' \(did you mean frame.r_c"):
        Actuator(fmu_path, **{"frame.r_cc": 0.05})
    with pytest.raises(ValueError, match="parameter frame.enabled = 'maybe' is not a valid Boolean"):
        Actuator(fmu_path, **{"frame.enabled": "maybe"})


def test_result_has_every_output_and_the_inputs_with_units(act):
    res = act.run(MotionProfile(0.014).ramp(0.016, 1e-3), VoltageProfile.constant(1000.0), dt=0.1)
    for name in ("time", "V_B", "x", "v", "a", "F_a", "F_f", "F_ve", "F_em", "F_s", "q", "V_DE", "i_B", "C_DE",
                 "lambda", "E_field"):
        assert name in res.names
    assert res.units["F_a"] == "N" and res.units["x"] == "m" and res.units["time"] == "s"
    assert res["x"][-1] == pytest.approx(0.016) and res["time"][-1] == pytest.approx(2.0)


def test_fmu_refusal_reaches_the_user_readably(fmu_path):
    with Actuator(fmu_path, **{"elec.R_E": -5.0}) as a:
        with pytest.raises(FMUError, match=r"elec.R_E = -5 is out of range: allowed range is \(0, inf\)"):
            a.run(MotionProfile(0.02).hold(0.1))
        # and the instance is reusable after the refusal
        a.set_params({"elec.R_E": 1e5})
        assert len(a.run(MotionProfile(0.02).hold(0.1), dt=0.05)) == 3
    with Actuator(fmu_path) as a:
        with pytest.raises(FMUError, match="reaches"):
            a.run(MotionProfile(0.02).ramp(0.2, 1.0), dt=0.01)


def test_reuse_across_runs_is_identical(act):
    motion, volts, _ = work_cycle_profiles(2e-3)
    a = act.run(motion, volts, dt=0.05)
    b = act.run(motion, volts, dt=0.05)
    assert np.array_equal(a.data, b.data)


def test_stepping_agrees_exactly_with_fmpy_simulate_fmu(act, fmu_path):
    """The same inputs fed by fmpy's own master give bit-identical outputs."""
    motion = MotionProfile(0.014).hold(0.5).move(0.030, 2e-3, 4e-3).hold(1.0).step(0.025).ramp(0.020, 1e-3)
    volts = VoltageProfile(0.0).set(0.5, 4000.0).set(3.3, 0.0).set(6.05, 2500.0)
    dt = 0.02
    ours = act.run(motion, volts, dt=dt)
    table = act.input_table(motion, volts, dt=dt)
    theirs = simulate_fmu(str(fmu_path), stop_time=float(ours["time"][-1]), output_interval=dt, input=table,
                          relative_tolerance=act.tolerance, logger=lambda *a: None, output=list(act.outputs))
    assert np.array_equal(theirs["time"], ours["time"])
    for name in act.outputs:
        assert np.array_equal(theirs[name], ours[name]), name


def test_crosscheck_folder_replays_in_fmpy(tmp_path, fmu_path):
    folder = write_crosscheck(tmp_path / "cc", dt=0.05)
    names = {p.name for p in folder.iterdir()}
    assert names == {"ConstantForceDEA.fmu", "ConstantForceDEA_in.csv", "ConstantForceDEA_ref.csv",
                     "ConstantForceDEA_ref.opt", "README.md"}
    opt = dict(line.split(", ") for line in (folder / "ConstantForceDEA_ref.opt").read_text().splitlines())
    ref = read_csv(str(folder / "ConstantForceDEA_ref.csv"))
    res = simulate_fmu(str(folder / "ConstantForceDEA.fmu"), stop_time=float(opt["StopTime"]),
                       output_interval=float(opt["StepSize"]), relative_tolerance=float(opt["RelTol"]),
                       input=read_csv(str(folder / "ConstantForceDEA_in.csv")), logger=lambda *a: None,
                       output=list(ref.dtype.names[1:]))
    assert np.array_equal(res["time"], ref["time"])
    for name in ref.dtype.names[1:]:
        np.testing.assert_allclose(res[name], ref[name], rtol=1e-14, atol=0, err_msg=name)


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_scenario_runs_writes_its_files_and_summary_matches_its_csv(name, tmp_path, fmu_path):
    out = tmp_path / name
    rc = cli_main(["--fmu", str(fmu_path), "run", name, "--out", str(out), "--quiet"])
    assert rc == 0
    csv_path = out / f"{name}.csv"
    summary = json.loads((out / f"{name}_summary.json").read_text())
    pngs = sorted(out.glob("*.png"))
    assert pngs and all(p.stat().st_size > 10_000 for p in pngs)
    runs = read_reference(csv_path)  # the same run,column layout as the references
    if name == "thrust":
        r = runs["thrust"]
        t_open = float(r["time"][np.argmax(r["x"])])
        op = (r["time"] > 0) & (r["time"] <= t_open + 1e-12)
        mean, lo, hi = band_over(r["x"][op], r["F_a"][op], 19 * MM, 33 * MM)
        assert summary["on_thrust_mean_N"] == pytest.approx(mean, rel=1e-12)
        assert summary["on_thrust_band_N"] == pytest.approx(hi - lo, rel=1e-12)
    elif name == "ramp-hold":
        assert len(runs) == 10
        r0 = runs["1mm/s_0V"]
        assert summary["runs"]["1"]["peak_F_ve_0V_N"] == pytest.approx(np.max(r0["F_ve"]), rel=1e-12)
        assert summary["runs"]["1"]["maxwell_vs_eq7_max_abs_N"] < 1e-4  # the difference of runs is eq. 7
    elif name == "work-cycle":
        assert len(runs) == 5
        assert set(summary["runs"]) == {"0.4", "0.8", "2", "5", "10"}
    elif name == "cyclic":
        r = runs["cyclic"]
        assert summary["min_F_f_N"] == pytest.approx(np.min(r["F_f"][r["time"] > 0]), rel=1e-12)
        assert summary["cycles"] == 14 and set(summary["last_cycle"]) == {"0", "3000", "6000"}
    else:
        s = summary
        assert s["charge_time_constant_measured_s"] == pytest.approx(s["charge_time_constant_model_s"], rel=1e-3)
        for fitted, model in zip(s["force_relaxation_time_constants_fitted_s"], s["prony_time_constants_s"]):
            assert fitted == pytest.approx(model, rel=1e-3)
        assert s["current_spike_after_jump_A"] == pytest.approx(s["current_spike_after_jump_model_A"], rel=1e-3)


def test_work_cycle_actuation_force_falls_with_speed(act):
    """Seed Fig. 17: the viscoelastic film's actuation force decreases as the speed grows."""
    out = SCENARIOS["work-cycle"](act, speeds_mm_s=(0.4, 2.0, 10.0))
    d = [out.summary["runs"][k]["delta_F_f_mean_N"] for k in ("0.4", "2", "10")]
    assert d[0] > d[1] > d[2]


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "deasim", *args], capture_output=True, text=True, timeout=300)


def test_cli_exit_codes_and_readable_errors(tmp_path):
    r = run_cli("run", "no-such-scenario", "--out", str(tmp_path))
    assert r.returncode == 2 and "unknown scenario 'no-such-scenario'" in r.stderr and "Traceback" not in r.stderr
    r = run_cli("run", "thrust", "--param", "frame.r_cc=0.05", "--out", str(tmp_path), "--quiet")
    assert r.returncode == 2 and "did you mean frame.r_c" in r.stderr and "Traceback" not in r.stderr
    r = run_cli("run", "thrust", "--param", "elec.R_E=abc", "--out", str(tmp_path), "--quiet")
    assert r.returncode == 2 and "not a number" in r.stderr
    r = run_cli("run", "thrust", "--param", "prony.c1=0.9", "--out", str(tmp_path), "--quiet")
    assert r.returncode == 1 and "prony.c1 + prony.c2 = 1.002" in r.stderr and "Traceback" not in r.stderr
    r = run_cli("run", "thrust", "--params", str(tmp_path / "missing.json"), "--out", str(tmp_path))
    assert r.returncode == 2 and "cannot read parameters" in r.stderr
    r = run_cli("run", "thrust", "--params", str(PARAMS), "--param", "elec.R_E=2e5", "--out", str(tmp_path), "--quiet")
    assert r.returncode == 0, r.stderr
    assert "on_thrust_band_N" in r.stdout


def test_committed_reference_results_still_hold(act):
    report = check_all(act=act)
    assert set(report) == set(SCENARIOS)
    problems = [f"{name}: {p}" for name, ps in report.items() for p in ps]
    assert not problems, "\n".join(problems[:30]) + (
        "\nThe model's results changed beyond the reference tolerance. If intended, run "
        "`python -m deasim reference --update` and commit python/deasim/data/reference/*.csv.")


def test_reference_comparison_catches_a_change(act):
    from deasim.experiments.reference import compare, read_reference

    out = SCENARIOS["thrust"](act)
    ref = read_reference(REFERENCE_DIR / "thrust.csv")
    assert compare(out, ref) == []
    ref["thrust"]["F_a"] = ref["thrust"]["F_a"] * (1 + 1e-5)
    problems = compare(out, ref)
    assert len(problems) == 1 and "F_a" in problems[0] and "of its range" in problems[0]


@pytest.mark.parametrize("fmi", [2, 3])
def test_the_c_step_loop_gives_the_python_loops_results_bit_for_bit(monkeypatch, fmi):
    """Actuator.run's steps in libdeafilm's C loop (deasim_step_loop) and in
    the Python loop: the same calls with the same values, the same bits; and
    a refused step raises the same error in both."""
    import deasim.runtime.fmu as fmu_module
    from deasim import Actuator, FMUError
    from deasim.experiments.scenarios import work_cycle_profiles

    assert fmu_module.native_step_loop() is not None  # the wheel's library is there
    motion, volts, _ = work_cycle_profiles()
    results = {}
    for native in (True, False):
        if not native:
            monkeypatch.setattr(fmu_module, "native_step_loop", lambda: None)
        with Actuator(fmi=fmi) as act:
            res = act.run(motion, volts, dt=1e-3)
            results[native] = np.column_stack([res[k] for k in res.names])
            with pytest.raises(FMUError) as refused:
                act.run(MotionProfile(0.014).ramp(0.2, 0.5), VoltageProfile(0.0), dt=1e-3)
            results[(native, "error")] = str(refused.value)
    assert results[True].shape == results[False].shape and np.array_equal(results[True], results[False])
    assert results[(True, "error")] == results[(False, "error")]
