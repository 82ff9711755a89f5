"""Identification of the film's constants: on data the FMU itself
generates with constants unknown to the fit, the refined fit predicts every
validation test within 0.5 % RMS of its force range; the seed's two-step
procedure alone does not."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from deasim import Actuator
from deasim.tools.fit import FILM_KEYS, Measurement, from_z, profiles_of, to_z
from deasim.runtime.profiles import VoltageProfile
from deasim.experiments.scenarios import MM, ramp_hold_motion

TRUE = {"ogden.mu1": 90000.0, "ogden.alpha1": 1.9, "ogden.mu2": 10.0, "ogden.alpha2": 6.2,
        "prony.c1": 0.35, "prony.nu1": 1.0, "prony.c2": 0.42, "prony.nu2": 0.1}


def ramp_hold_data(fmu_path, speed_mm_s: float, noise: float, rng) -> tuple[Measurement, np.ndarray]:
    """The seed's ramp-hold test at 50 Hz, as the rig would log it, plus the clean force."""
    motion = ramp_hold_motion(speed_mm_s * MM)
    t = np.arange(0.0, motion.end_time, 0.02)
    with Actuator(fmu_path, tolerance=1e-10, **{"frame.enabled": False}, **TRUE) as act:
        clean = act.run(motion, VoltageProfile(0.0), grid=t, outputs=["F_f"])["F_f"]
    x = np.array([motion.state(float(tt))[0] for tt in t])
    return Measurement(f"ramphold_{speed_mm_s:g}mm_s", t, x, np.zeros(t.size), clean + rng.normal(0, noise, t.size)), clean


def test_parameter_transform_keeps_the_model_physical():
    p = from_z(np.array([1.0, -1.0, 20.0, 3.0, 11.0, -11.0, 9.0, 0.01]))
    assert p["prony.c1"] >= 0 and p["prony.c2"] >= 0 and p["prony.c1"] + p["prony.c2"] < 1
    assert p["prony.nu1"] > p["prony.nu2"] > 0
    assert all(p[k] > 0 for k in ("ogden.mu1", "ogden.alpha1", "ogden.mu2", "ogden.alpha2"))
    back = from_z(to_z(TRUE))
    assert all(back[k] == pytest.approx(TRUE[k], rel=1e-12) for k in FILM_KEYS)


def test_measurement_csv_round_trip_and_refusals(tmp_path):
    m = Measurement("m", np.arange(20) * 0.1, np.linspace(0.014, 0.02, 20), np.zeros(20), np.linspace(1, 2, 20))
    back = Measurement.read(m.write(tmp_path / "m.csv"))
    assert np.array_equal(back.F, m.F) and np.array_equal(back.t, m.t)
    (tmp_path / "bad.csv").write_text("t,x,V,F\n0,1,2,3\n")
    with pytest.raises(ValueError, match="header must hold time,x,V_B,F_f"):
        Measurement.read(tmp_path / "bad.csv")


@pytest.fixture(scope="module")
def acceptance(tmp_path_factory, fmu_path):
    rng = np.random.default_rng(2026)
    folder = tmp_path_factory.mktemp("fit")
    files, clean = {}, {}
    for s in (10, 1, 0.1, 0.5, 5):
        m, c = ramp_hold_data(fmu_path, s, 0.05, rng)
        files[s] = m.write(folder / f"{m.name}.csv")
        clean[s] = c
    out = folder / "FITTED.json"
    cmd = [sys.executable, "-m", "deasim", "--fmu", str(fmu_path), "fit", "--elastic", str(files[10]),
           "--relaxation", str(files[1]), "--validate", str(files[0.1]), "--validate", str(files[0.5]),
           "--validate", str(files[5]), "--out", str(out)]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    return files, clean, out, run


def test_refined_fit_predicts_the_validation_tests_and_the_seed_procedure_does_not(acceptance, fmu_path):
    files, clean, out, run = acceptance
    doc = json.loads(out.read_text())
    fitted, two_step = doc["values"], doc["fit"]["two_step"]
    for s in (0.1, 0.5, 5):
        m = Measurement.read(files[s])
        motion, volts = profiles_of(m)
        errors = {}
        for label, film in (("refined", fitted), ("two-step", two_step)):
            with Actuator(fmu_path, tolerance=1e-10, **{"frame.enabled": False},
                          **{k: film[k] for k in FILM_KEYS}) as act:
                F = act.run(motion, volts, grid=m.t, outputs=["F_f"])["F_f"]
            errors[label] = 100 * np.sqrt(np.mean((F - clean[s]) ** 2)) / np.ptp(clean[s])
        print(f"{s} mm/s: refined {errors['refined']:.3f} %, two-step {errors['two-step']:.3f} % of range")
        assert errors["refined"] <= 0.5, (s, errors)
        assert errors["two-step"] > 2 * errors["refined"] and errors["two-step"] > 0.5, (s, errors)


def test_fitted_json_is_a_parameters_file_with_errors_and_correlation(acceptance, fmu_path, tmp_path):
    _, _, out, run = acceptance
    doc = json.loads(out.read_text())
    assert set(FILM_KEYS) <= set(doc["values"])
    assert doc["values"]["prony.c1"] + doc["values"]["prony.c2"] < 1
    se = doc["fit"]["standard_errors"]
    assert all(np.isfinite(se[k]) and se[k] >= 0 for k in FILM_KEYS)
    corr = np.array(doc["fit"]["correlation"]["matrix"])
    assert corr.shape == (8, 8) and np.allclose(np.diag(corr), 1.0, atol=1e-6)
    assert "RMS error" in run.stdout and "fit took" in run.stdout
    assert all((out.parent / f"fit_{n}.png").exists() for n in ("ramphold_10mm_s", "ramphold_0.1mm_s"))
    r = subprocess.run([sys.executable, "-m", "deasim", "--fmu", str(fmu_path), "run", "thrust", "--params", str(out),
                        "--out", str(tmp_path), "--quiet"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr


def test_with_voltage_and_current_the_electrical_constants_are_fitted_too(fmu_path):
    """Data at 4 kV with a current column: the Maxwell force is part of the model
    and eps_r, R_L (and R_E, weakly) are identified alongside the film."""
    from deasim.tools.fit import fit_film

    true_elec = {"film.eps_r": 4.0, "elec.R_E": 1e5, "elec.R_L": 5e10}
    rng = np.random.default_rng(5)
    data = []
    for s in (10, 1):
        motion = ramp_hold_motion(s * MM)
        t = np.arange(0.0, motion.end_time, 0.02)
        with Actuator(fmu_path, tolerance=1e-10, **{"frame.enabled": False}, **TRUE, **true_elec) as act:
            r = act.run(motion, VoltageProfile(4000.0), grid=t, outputs=["F_f", "i_B"])
        x = np.array([motion.state(float(tt))[0] for tt in t])
        data.append(Measurement(f"v{s}", t, x, np.full(t.size, 4000.0), r["F_f"] + rng.normal(0, 0.05, t.size),
                                r["i_B"] * (1 + rng.normal(0, 0.002, t.size))))
    res = fit_film(data[0], data[1], fmu=fmu_path, starts=2)
    assert set(res.std_errors) == set(FILM_KEYS) | {"film.eps_r", "elec.R_E", "elec.R_L"}
    assert res.values["film.eps_r"] == pytest.approx(4.0, rel=0.02)
    assert res.values["elec.R_L"] == pytest.approx(5e10, rel=0.05)
    assert res.rms["refined"]["v1"]["rms_percent_of_range"] < res.rms["two_step"]["v1"]["rms_percent_of_range"]


@pytest.mark.parametrize("start_method", ["spawn", "forkserver"])
def test_a_refinement_start_runs_the_same_in_a_spawned_worker(fmu_path, start_method):
    """The pool's job is plain picklable data (no global set before a fork):
    a worker started with spawn, as on macOS and Windows, gives exactly what
    the same start gives in this process."""
    import multiprocessing as mp

    from deasim.tools.fit import Z_BOUNDS, RefineJob, to_z

    motion = ramp_hold_motion(10 * MM, hold=2.0)
    t = np.arange(0.0, motion.end_time, 0.1)
    with Actuator(fmu_path, tolerance=1e-8, **{"frame.enabled": False}, **TRUE) as act:
        r = act.run(motion, VoltageProfile(0.0), grid=t, outputs=["F_f"])
    x = np.array([motion.state(float(tt))[0] for tt in t])
    m = Measurement("fast", t, x, np.zeros(t.size), r["F_f"])
    job = RefineJob({"frame.enabled": False}, str(fmu_path), (m,), Z_BOUNDS, max_nfev=3)
    z0 = np.clip(to_z(TRUE) + 0.05, Z_BOUNDS[0] + 1e-9, Z_BOUNDS[1] - 1e-9)
    here = job(z0)
    with mp.get_context(start_method).Pool(2) as pool:
        there = pool.map(job, [z0, z0])
    for result in there:
        assert np.array_equal(result[0], here[0]) and result[1] == here[1] and result[2] == here[2]
