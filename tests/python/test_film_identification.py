"""The film from lab tests (issue 27): the specimen in the FMU's C against
the FMU itself and against closed forms, lab files as labs write them, and
`deasim identify` / `deasim predict` on the public VHB 4910 measurements
(tests/data/vhb4910, github.com/Chongran-Zhao/VHB4910_data @ a23efd8) and on
FMU-generated data with noise."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from deasim import Actuator
from deasim.experiments.scenarios import MM, ramp_hold_motion
from deasim.film.identify import SpecimenTest, identify, metrics
from deasim.film.labdata import LabTest, read_test
from deasim.film.library import FilmLaw, FilmLibraryError, Geometry, elastic, run_specimen
from deasim.runtime.parameters import load_parameters
from deasim.runtime.profiles import VoltageProfile
from deasim.runtime.resources import data_dir

# one worker runs the module, so that its fits (module fixtures) are made once
pytestmark = pytest.mark.xdist_group("film-identification")

DATA = Path(__file__).resolve().parents[1] / "data" / "vhb4910"
RELAXATION = sorted((DATA / "single-step-relaxation").glob("*.csv"))
LOADING = sorted((DATA / "uniaxial-loading-unloading").glob("*.csv"))
VHB = Geometry("uniaxial", 0.080, 22e-6)  # the dataset's L0 and cross-section
DEFAULTS = load_parameters(data_dir() / "parameters.json")
SEED_LAW = FilmLaw.from_parameters(DEFAULTS)


def vhb_tests(paths: list[Path]) -> list[SpecimenTest]:
    return [SpecimenTest(read_test(p), VHB) for p in paths]


# -- the specimen is the FMU's film ------------------------------------------------

def test_pure_shear_specimen_is_the_fmus_film_without_its_frame(fmu_path):
    """The library's exact hereditary integral and the FMU's CVODE (rtol
    1e-11) on the seed's ramp-hold at 5 mm/s: one law, two integrators."""
    motion = ramp_hold_motion(5 * MM)
    t = np.arange(0.0, motion.end_time, 0.01)
    with Actuator(fmu_path, tolerance=1e-11, **{"frame.enabled": False}) as act:
        fmu_force = act.run(motion, VoltageProfile(0.0), grid=t, outputs=["F_ve"])["F_ve"]
    x = np.array([motion.state(float(tt))[0] for tt in t])
    g = Geometry("pure-shear", DEFAULTS["film.x_ref"], DEFAULTS["film.y_ref"] * DEFAULTS["film.z_ref"],
                 DEFAULTS["film.lambda_p"])
    peak = np.max(fmu_force)
    # the library takes sigma_e linear in time over stretch substeps (film_specimen.c):
    # measured 3.9e-8 of the peak at its default 4e-3, 3.2e-9 at 1e-3, the square law
    errors = [np.max(np.abs(run_specimen(g, SEED_LAW, t, x - DEFAULTS["film.x_ref"], step).force - fmu_force)) / peak
              for step in (0.0, 1e-3)]
    assert errors[0] <= 1e-7 and errors[1] <= 1e-8 and errors[0] / errors[1] >= 8.0, errors


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_the_fmu_takes_three_ogden_and_four_prony_terms(fmu_path, fmi_type):
    """A film with every term (p = 3, r = 4) in the FMU, frame off, in both
    interfaces (ME: stock fmpy's CVODE), against the specimen library on the
    seed's ramp-hold at 10 mm/s; and the default film is unchanged by the
    unused terms (their defaults are zeros)."""
    from fmpy import simulate_fmu

    law = FilmLaw((3.0e5, 40.0, -900.0), (1.7, 6.0, -2.0), (0.4, 0.1, 0.1, 0.05), (20.0, 2.0, 0.2, 0.01))
    motion = ramp_hold_motion(10 * MM)
    t = np.arange(0.0, motion.end_time, 0.01)
    x = np.array([motion.state(float(tt))[0] for tt in t])
    # each row's v is that of the segment it starts, so that Co-Simulation's
    # x + v tau over a step is the table's linear interpolation, as the library's
    v = np.append(np.diff(x) / np.diff(t), 0.0)
    table = np.array(list(zip(t, x, v)), dtype=[("time", float), ("x", float), ("v", float)])
    res = simulate_fmu(str(fmu_path), fmi_type=fmi_type, relative_tolerance=1e-10, start_time=0.0,
                       stop_time=float(t[-1]), output_interval=0.01, input=table, output=["F_ve"],
                       start_values={"frame.enabled": False, "x": float(x[0]), **law.parameters()})
    if fmi_type == "ModelExchange":  # the rows before and after an event: the last of each time
        keep = np.append(np.diff(res["time"]) > 0, True)
        res = res[keep]
    g = Geometry("pure-shear", DEFAULTS["film.x_ref"], DEFAULTS["film.y_ref"] * DEFAULTS["film.z_ref"],
                 DEFAULTS["film.lambda_p"])
    lib = run_specimen(g, law, res["time"], np.interp(res["time"], t, x) - DEFAULTS["film.x_ref"], 1e-3).force
    # measured 1.6e-8 of the peak in both interfaces (the solvers at rtol 1e-10)
    assert np.max(np.abs(res["F_ve"] - lib)) <= 2e-7 * np.max(lib)


@pytest.mark.parametrize("mode", ["uniaxial", "equibiaxial"])
def test_the_fmu_as_a_test_specimen_is_the_library_specimen_slack_included(fmu_path, mode):
    """film.deformation makes the position FMU a uniaxial or equibiaxial
    specimen (frame off, film.slack on): over a VHB-like test (to stretch 3
    at 0.05 1/s, back to 1.2 faster than the film recovers, held) its F_f is
    the library's force, zero where the film is slack, in Co-Simulation."""
    from fmpy import simulate_fmu

    law = FilmLaw((3.0e4, -2.0e3), (2.2, -2.0), (0.5, 0.2), (0.8, 0.02))
    L0 = 0.08
    t = np.arange(0.0, 120.0, 0.01)
    x = L0 * np.interp(t, [0, 40, 44, 120], [1.0, 3.0, 1.2, 1.2])
    v = np.append(np.diff(x) / np.diff(t), 0.0)
    table = np.array(list(zip(t, x, v)), dtype=[("time", float), ("x", float), ("v", float)])
    params = {"film.deformation": 1 if mode == "uniaxial" else 2, "film.lambda_p": 1.0, "film.slack": True,
              "frame.enabled": False, "film.x_ref": L0, "film.y_ref": 0.011, "film.z_ref": 0.002, "x": L0,
              **law.parameters()}
    res = simulate_fmu(str(fmu_path), fmi_type="CoSimulation", relative_tolerance=1e-10, start_time=0.0,
                       stop_time=float(t[-1]), output_interval=0.01, input=table, output=["F_f", "F_ve", "z", "lambda"],
                       start_values=params, logger=lambda *a: None)
    lib = run_specimen(Geometry(mode, L0, 0.011 * 0.002), law, res["time"], np.interp(res["time"], t, x) - L0, 1e-3)
    assert lib.slack.sum() > 100 and np.all(res["F_f"][lib.slack] == 0.0)
    assert np.max(np.abs(res["F_f"] - lib.force)) <= 1e-7 * lib.force.max()
    # the thickness of the deformation: z' lambda^-1/2 or z' lambda^-2
    np.testing.assert_allclose(res["z"], 0.002 * res["lambda"] ** (-0.5 if mode == "uniaxial" else -2.0), rtol=1e-14)


@pytest.mark.parametrize("mode, k", [(0, 2), (1, 1), (2, 4)])
def test_the_specimens_electrical_part_in_closed_form(fmu_path, mode, k):
    """The electrical part in each deformation, at rest under 3 kV: C =
    eps x' y' / z' lambda^k (lambda_p = 1), q = C V R_L / (R_E + R_L), and the
    Maxwell force -(k / 2) q^2 / (C x), eq. (7) generalised: -(q^2/2) dC/dx / C^2."""
    x, V, eps_r = 0.012, 3000.0, 4.5
    params = {"film.deformation": mode, "film.lambda_p": 1.0, "frame.enabled": False, "film.eps_r": eps_r}
    with Actuator(fmu_path, **params) as act:
        from deasim.runtime.profiles import MotionProfile
        res = act.run(MotionProfile(x).hold(1.0), VoltageProfile(V), grid=np.array([0.0, 1.0]),
                      outputs=["C_DE", "q", "F_em", "z"])
    x_ref, y_ref, z_ref = DEFAULTS["film.x_ref"], DEFAULTS["film.y_ref"], DEFAULTS["film.z_ref"]
    C = 8.8541878128e-12 * eps_r * x_ref * y_ref / z_ref * (x / x_ref) ** k
    q = C * V * DEFAULTS["elec.R_L"] / (DEFAULTS["elec.R_E"] + DEFAULTS["elec.R_L"])
    np.testing.assert_allclose(res["C_DE"][-1], C, rtol=1e-13)
    np.testing.assert_allclose(res["q"][-1], q, rtol=1e-9)
    np.testing.assert_allclose(res["F_em"][-1], -0.5 * k * q * q / (C * x), rtol=1e-9)


@pytest.mark.parametrize("mode, thinning", [("uniaxial", 0.5), ("equibiaxial", 2.0), ("pure-shear", 1.0)])
def test_elastic_stress_of_each_deformation_in_closed_form(mode, thinning):
    """eq. (13) with the thickness stretch lambda^-b of the deformation, and
    its derivative against a central difference."""
    law = FilmLaw((1.2e5, -3.0e3, 40.0), (1.6, -2.5, 5.0))
    lam = np.array([0.6, 1.0, 1.7, 3.0, 6.0])
    sigma, k = elastic(mode, law, lam)
    expected = sum(m * (lam ** a - lam ** (-thinning * a)) for m, a in zip(law.mu, law.alpha))
    np.testing.assert_allclose(sigma, expected, rtol=1e-13, atol=1e-9)
    h = 1e-6
    fd = (elastic(mode, law, lam + h)[0] - elastic(mode, law, lam - h)[0]) / (2 * h)
    np.testing.assert_allclose(k, fd, rtol=1e-7)


def test_a_step_then_hold_relaxes_as_the_prony_function():
    """A stretch applied in 1 us and held: F(t) = A0 sigma_e(lambda) g(t) /
    lambda (eqs. 14, 19, 23), g(t) = c0 + sum c_i exp(-nu_i t)."""
    law = FilmLaw((2.0e4, 5.0e2), (2.0, 4.0), (0.3, 0.2, 0.1, 0.05), (20.0, 2.0, 0.2, 0.02))
    g = Geometry("uniaxial", 0.05, 1e-5)
    t = np.concatenate([[0.0, 1e-6], np.geomspace(1e-3, 300.0, 200)])
    d = np.where(t > 0, 0.05 * 1.5, 0.0)
    force = run_specimen(g, law, t, d).force
    lam = 2.5
    sigma_e = elastic("uniaxial", law, np.array([lam]))[0][0]
    g_t = (1 - sum(law.c)) + sum(c * np.exp(-nu * (t - 1e-6)) for c, nu in zip(law.c, law.nu))
    np.testing.assert_allclose(force[1:], g.area * sigma_e * g_t[1:] / lam, rtol=2e-5)


def test_a_slack_membrane_carries_nothing_and_its_history_goes_on():
    """Unloading faster than the film recovers: where the flat film's stress
    would be compressive the force is zero and the sample flagged; the flat
    film's stress is the hereditary integral (eq. 19) by quadrature, which
    the force follows wherever it is positive."""
    law = FilmLaw((3.0e4,), (2.0,), (0.6,), (0.1,))
    g = Geometry("uniaxial", 0.1, 1e-5)
    t = np.linspace(0.0, 40.0, 4001)
    lam = np.interp(t, [0, 10, 12, 40], [1.0, 3.0, 1.2, 1.2])
    res = run_specimen(g, law, t, (lam - 1.0) * 0.1)
    assert np.all(res.force >= 0.0) and res.slack.any() and not res.slack[-1]
    assert np.all(res.force[res.slack] == 0.0)
    # eq. (19): sigma(t) = g(0) sigma_e(t) + int_0^t dg/ds(t - s) sigma_e(s) ds, by the trapezoid rule
    sigma_e = sum(m * (lam ** a - lam ** (-a / 2)) for m, a in zip(law.mu, law.alpha))
    flat = np.empty_like(t)
    for k in range(t.size):
        kernel = -law.c[0] * law.nu[0] * np.exp(-law.nu[0] * (t[k] - t[: k + 1]))
        flat[k] = sigma_e[k] + np.trapezoid(kernel * sigma_e[: k + 1], t[: k + 1]) if k else sigma_e[0]
    expected = np.where(flat > 0, g.area * flat / lam, 0.0)
    # the slack intervals agree, away from their ends, and the forces do
    assert np.max(np.abs(res.force - expected)) <= 2e-3 * res.force.max()


def test_the_library_refuses_bad_values_with_their_range():
    g = Geometry("uniaxial", 0.08, 22e-6)
    t = np.array([0.0, 1.0, 2.0])
    with pytest.raises(FilmLibraryError, match=r"prony.c1 = 1.5 is out of range: allowed range is \[0, 1\]"):
        run_specimen(g, FilmLaw((1e4,), (2.0,), (1.5,), (1.0,)), t, np.zeros(3))
    with pytest.raises(FilmLibraryError, match=r"displacement = -0.09 m is out of range: allowed range is \(-0.08, inf\)"):
        run_specimen(g, SEED_LAW, t, np.array([0.0, -0.09, 0.0]))
    with pytest.raises(FilmLibraryError, match="time must increase"):
        run_specimen(g, SEED_LAW, np.array([0.0, 1.0, 1.0]), np.zeros(3))
    with pytest.raises(FilmLibraryError, match=r"prestretch = 3 is out of range for a uniaxial specimen"):
        run_specimen(Geometry("uniaxial", 0.08, 22e-6, 3.0), SEED_LAW, t, np.zeros(3))
    with pytest.raises(FilmLibraryError, match=r"ogden.mu1 \* ogden.alpha1 = -20000 is out of range"):
        run_specimen(g, FilmLaw((-1e4,), (2.0,)), t, np.zeros(3))
    with pytest.raises(FilmLibraryError, match=r"Ogden terms = 4 is out of range: allowed range is \[1, 3\]"):
        run_specimen(g, FilmLaw((1.0,) * 4, (2.0,) * 4), t, np.zeros(3))


# -- lab files -----------------------------------------------------------------------

ROWS = [(0.1 * k, 0.5 * k, 0.01 * k * k) for k in range(12)]


@pytest.mark.parametrize("name, encoding, header, fmt", [
    ("quoted-gbk", "gb18030", "时间,位移,力\n(s),(mm),(N)\n", '"{:.4f}","{:.4f}","{:.4f}"'),
    ("semicolon-decimal-comma", "cp1252", "Zeit;Weg;Kraft\n[s];[mm];[N]\nPrüfung Nr. 3\n", "{:.4f};{:.4f};{:.4f}"),
    ("tab-utf16", "utf-16", "Temps\tDéplacement\tForce\n", "{:.4f}\t{:.4f}\t{:.4f}\t7"),
    ("blank-shift-jis", "shift_jis", "時間 変位 荷重\n", "{:.4f}   {:.4f}  {:.4f}"),
    ("utf8-bom-crlf", "utf-8-sig", "time,displacement,force,extra\r\n", "{:.4f},{:.4f},{:.4f},x"),
])
def test_lab_files_in_their_encodings_and_separators(tmp_path, name, encoding, header, fmt):
    body = "\n".join(fmt.format(*r) for r in ROWS)
    if "decimal-comma" in name:
        body = body.replace(".", ",")
    path = tmp_path / f"{name}.csv"
    path.write_bytes((header + body + "\n").encode(encoding))
    test = read_test(path)
    np.testing.assert_allclose(test.t, [r[0] for r in ROWS], atol=1e-12)
    np.testing.assert_allclose(test.displacement, [r[1] * 1e-3 for r in ROWS], atol=1e-12)  # mm -> m
    np.testing.assert_allclose(test.force, [r[2] for r in ROWS], atol=1e-4)
    assert len(test.header) == header.count("\n")


def test_lab_files_that_cannot_be_used_say_where(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,d,F\n" + "\n".join(f"{k},{k},{k}" for k in range(12)) + "\n5,oops,3\n")
    with pytest.raises(ValueError, match=r"bad.csv:14: a line among the data is not three numbers"):
        read_test(bad)
    bad.write_text("t,d,F\n" + "\n".join(f"{k % 6},{k},{k}" for k in range(12)) + "\n")
    with pytest.raises(ValueError, match=r"data row 7: time 0 s does not increase"):
        read_test(bad)
    bad.write_text("t,d,F\n1,2,3\n")
    with pytest.raises(ValueError, match="1 data rows .* at least 10 are needed"):
        read_test(bad)


def test_every_committed_vhb_file_reads_with_its_stretch():
    for path in RELAXATION + LOADING:
        test = read_test(path)
        assert test.t.size > 50 and test.t[-1] > 30
    peaks = [read_test(p).displacement.max() / VHB.gauge_length + 1 for p in RELAXATION]
    # the grips overshoot their target by about 1 mm (0.014 in stretch)
    np.testing.assert_allclose(peaks, [1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0], atol=0.02)


# -- the VHB 4910 measurements ---------------------------------------------------------

@pytest.fixture(scope="module")
def vhb_fit():
    return identify(vhb_tests(RELAXATION), ogden=2, prony=2)


def test_the_seeds_law_fits_the_eight_relaxation_tests(vhb_fit):
    """Bars: the QLV law cannot follow the stretch dependence of the
    relaxation (test_the_stated_limit_of_qlv), which leaves 2.8 to 4.9 % of
    peak RMS (measured with p = 2, r = 2); a bar of 6 % per test and 4 % on
    average fails a fit that lost a term or a start that stopped early (the
    worst start of this fit is within 0.5 % of the best's cost; an
    elastic-only film leaves about 15 %). The peak forces are the
    ramp's, which the law follows within 5 % (measured -3.9 to +4.8 %)."""
    rms = [m.rms_percent_of_peak for m in vhb_fit.metrics]
    assert max(rms) <= 6.0 and np.mean(rms) <= 4.0, rms
    assert max(abs(m.peak_error_percent) for m in vhb_fit.metrics) <= 6.0
    costs = sorted(s.cost for s in vhb_fit.starts)
    assert all(s.ok for s in vhb_fit.starts)
    # several starts reach the same optimum: the search is not a lucky one
    assert costs[1] <= costs[0] * 1.01
    # the constants are determined, and stable wherever the actuator works
    assert all(c.determined for c in vhb_fit.constants)
    lo, hi = vhb_fit.stable_range
    assert lo < 1 / 7.2 and hi >= 7.2


@pytest.fixture(scope="module")
def vhb_fit_r4():
    # the first two starts, one of each sign pattern: the four reach two optima (costs
    # 0.002553 and 0.002567), the first start the better (measured with all four)
    return identify(vhb_tests(RELAXATION), ogden=2, prony=4, max_starts=2)


def test_more_prony_terms_fit_better_and_stay_determined(vhb_fit, vhb_fit_r4):
    rms = [m.rms_percent_of_peak for m in vhb_fit_r4.metrics]
    assert max(rms) <= 4.5 and np.mean(rms) <= 3.0, rms  # measured 1.6 to 3.6, mean 2.5
    assert np.mean(rms) < np.mean([m.rms_percent_of_peak for m in vhb_fit.metrics]) - 0.5
    assert all(c.determined for c in vhb_fit_r4.constants)


def test_cross_validation_fit_to_stretch_4_predicts_5_and_6():
    """Fit on the six tests up to lambda = 4, predict lambda = 5 and 6
    (measured: RMS 3.3 and 6.9 % of peak, peaks -0.7 and -11 %): an
    extrapolation in stretch of the Ogden law; the bars are these plus the
    spread the fit itself leaves on the tests it saw (up to 4.4 %), rounded."""
    fit = identify(vhb_tests([p for p in RELAXATION if p.stem <= "4d0"]), ogden=2, prony=2)
    pred = [metrics(fit.law, t)[0] for t in vhb_tests([p for p in RELAXATION if p.stem > "4d0"])]
    assert [m.test for m in pred] == ["5d0", "6d0"]
    assert pred[0].rms_percent_of_peak <= 6.0 and pred[1].rms_percent_of_peak <= 10.0
    assert abs(pred[0].peak_error_percent) <= 5.0 and abs(pred[1].peak_error_percent) <= 15.0


def test_relaxation_constants_predict_the_loading_unloading_tests(vhb_fit):
    """Constant-rate loading and unloading at 0.01 to 0.05 1/s, predicted
    from the relaxation tests alone (measured: RMS 4.7 to 10.2 % of peak,
    peaks +2.6 to +11 %, loop areas +3 to +49 %: QLV relaxes too much on
    unloading, the stated limit). The films go slack on unloading as the
    data do: the model's force is zero there, never negative."""
    tests = vhb_tests(LOADING)
    for t in tests:
        m, model = metrics(vhb_fit.law, t)
        assert m.rms_percent_of_peak <= 12.0 and abs(m.peak_error_percent) <= 13.0, m
        assert m.loop_area_error_percent is not None and -10.0 <= m.loop_area_error_percent <= 60.0, m
        assert np.min(model) >= 0.0
        slack_data = t.data.force < 0.01 * t.data.peak_force
        assert np.any(model[slack_data] == 0.0)


def test_the_stated_limit_of_qlv(vhb_fit_r4):
    """What QLV cannot represent, with numbers (docs/film-from-lab-tests.md): the force kept
    after the 30-minute hold, as a fraction of the peak, grows with the
    stretch in the data (0.21 at 1.5 to 0.39 at 6). QLV follows part of that
    through the ramps' durations (2 to 20 s) but not all: with four Prony
    terms, enough for the time dependence, its error at the hold's end
    still runs from +2.8 % of peak at stretch 1.5 to -1.6 % at 6, one sign
    at small stretches and the other at large ones: the relaxation of VHB
    depends on the stretch, and QLV's single relaxation function does not."""
    tests = vhb_tests(RELAXATION)
    kept_data, end_error = [], []
    for t in tests:
        model = metrics(vhb_fit_r4.law, t)[1]
        kept_data.append(t.data.force[-1] / t.data.peak_force)
        end_error.append((model[-1] - t.data.force[-1]) / t.data.peak_force * 100.0)
    assert kept_data[-1] - kept_data[0] >= 0.15
    assert end_error[0] >= 2.0 and end_error[-1] <= -1.0, end_error
    assert np.corrcoef(np.log([1.5, 2, 2.5, 3, 3.5, 4, 5, 6]), end_error)[0, 1] <= -0.9


# -- synthetic data from the FMU ----------------------------------------------------------

def test_constants_are_recovered_from_fmu_generated_pure_shear_data_within_their_intervals(fmu_path):
    """The FMU with its frame off is the seed's pure-shear specimen: its
    ramp-hold tests at 1 and 10 mm/s, with 0.2 % of peak white noise (fixed
    seed), give back its constants within the intervals the fit reports
    (measured: all eight inside, the intervals 0.3 to 6 % of the values, 45 %
    for mu2 = 10 Pa, whose term matters only at the largest stretches)."""
    truth = {"ogden.mu1": 9.0e4, "ogden.alpha1": 1.9, "ogden.mu2": 10.0, "ogden.alpha2": 6.2,
             "prony.c1": 0.35, "prony.nu1": 1.0, "prony.c2": 0.42, "prony.nu2": 0.05}
    rng = np.random.default_rng(27)
    g = Geometry("pure-shear", DEFAULTS["film.x_ref"], DEFAULTS["film.y_ref"] * DEFAULTS["film.z_ref"],
                 DEFAULTS["film.lambda_p"])
    tests = []
    for speed in (1.0, 10.0):
        motion = ramp_hold_motion(speed * MM)
        t = np.arange(0.0, motion.end_time, 0.05)
        with Actuator(fmu_path, tolerance=1e-10, **{"frame.enabled": False}, **truth) as act:
            force = act.run(motion, VoltageProfile(0.0), grid=t, outputs=["F_ve"])["F_ve"]
        x = np.array([motion.state(float(tt))[0] for tt in t])
        noisy = force + rng.normal(0.0, 2e-3 * force.max(), t.size)
        data = LabTest(f"{speed:g}mm_s", t, x - DEFAULTS["film.x_ref"], noisy)
        tests.append(SpecimenTest(data, g))
    fit = identify(tests, ogden=2, prony=2)
    assert_intervals_cover(fit, truth)


def test_constants_are_recovered_from_fmu_generated_uniaxial_data_within_their_intervals(fmu_path):
    """The same on uniaxial tests made by the FMU as a uniaxial specimen
    (film.deformation = 1, slack allowed): relaxation at stretches 2 and 6
    and a loading-unloading to 3, 0.2 % of peak white noise (fixed seed)."""
    truth = FilmLaw((3.0e4, -2.0e3), (2.2, -2.0), (0.5, 0.2), (0.8, 0.02))
    rng = np.random.default_rng(7)
    L0, width, thickness = VHB.gauge_length, 0.011, 0.002
    tests = []
    for name, times, stretch in (("relax-2", [0, 2, 600], [1, 2, 2]), ("relax-6", [0, 10, 600], [1, 6, 6]),
                                 ("cycle-3", [0, 100, 200], [1, 3, 1])):
        t = np.unique(np.concatenate([np.linspace(0, times[1], 61), np.geomspace(times[1], times[-1], 200)]))
        x = L0 * np.interp(t, times, stretch)
        params = {"film.deformation": 1, "film.lambda_p": 1.0, "film.slack": True, "frame.enabled": False,
                  "film.x_ref": L0, "film.y_ref": width, "film.z_ref": thickness, **truth.parameters()}
        force = fmu_force_at(fmu_path, params, t, x)
        data = LabTest(name, t, x - L0, force + rng.normal(0, 2e-3 * force.max(), t.size))
        tests.append(SpecimenTest(data, Geometry("uniaxial", L0, width * thickness)))
    fit = identify(tests, ogden=2, prony=2)
    assert_intervals_cover(fit, truth.parameters())


def assert_intervals_cover(fit, truth: dict) -> None:
    """The reported 95 % intervals cover the truth as 95 % intervals should:
    with eight constants, all eight inside happens in only 2 draws of 3 even
    for exact intervals, so the bar is at most one outside, none beyond 1.8
    half-widths (3.5 standard deviations: 1 draw in 2,000 per constant), and
    every interval narrower than its value."""
    ratios = {c.name: abs(c.value - truth[c.name]) / c.half_width for c in fit.constants}
    assert sum(r > 1.0 for r in ratios.values()) <= 1 and max(ratios.values()) <= 1.8, ratios
    assert all(c.determined for c in fit.constants), fit.constants


def fmu_force_at(fmu_path, params: dict, t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """F_f of the position FMU at the times t, x moving linearly between them."""
    with Actuator(fmu_path, tolerance=1e-10, **params) as act:
        from deasim.runtime.profiles import MotionProfile
        motion = MotionProfile(float(x[0]), float(t[0]))
        for k in range(1, t.size):
            if x[k] != x[k - 1]:
                motion.ramp(float(x[k]), abs(x[k] - x[k - 1]) / (t[k] - t[k - 1]))
            else:
                motion.hold(float(t[k] - t[k - 1]))
        return act.run(motion, VoltageProfile(0.0), grid=t, outputs=["F_f"])["F_f"]


# -- the commands ----------------------------------------------------------------------------

def run_deasim(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "deasim", *args], capture_output=True, text=True, timeout=600)


def test_identify_then_predict_from_the_command_line(tmp_path):
    film = tmp_path / "film.json"
    geometry = ["--mode", "uniaxial", "--gauge-length", "80", "--area", "22"]
    fitted = RELAXATION[::3]  # three of the eight: the command, not the fit, is under test here
    r = run_deasim("identify", *map(str, fitted), *geometry, "--out", str(film), "--report", str(tmp_path / "fit"),
                   "--quiet")
    assert r.returncode == 0, r.stderr
    for text in ("Ogden p = 2, Prony r = 2", "fit window 0 to 1802.04 s", "weighting:", "95 % interval",
                 "correlations:", "Drucker stability", "RMS % of peak"):
        assert text in r.stdout, text
    doc = json.loads(film.read_text())
    assert set(doc["values"]) == {"ogden.mu1", "ogden.alpha1", "ogden.mu2", "ogden.alpha2",
                                  "prony.c1", "prony.nu1", "prony.c2", "prony.nu2"}
    assert len(doc["identification"]["metrics"]) == 3
    assert sorted(p.name for p in (tmp_path / "fit").glob("*.png")) == sorted(f"{p.stem}.png" for p in fitted)
    # the SSP start values, as fmpy's SSP reader takes them (validated against SSP 1.0's schema)
    from fmpy.ssp.ssd import read_ssv

    ssv = read_ssv(str(film.with_suffix(".ssv")), validate=True)
    assert {p.name: float(p.value) for p in ssv.parameters} == doc["values"]

    out = tmp_path / "pred.json"
    r = run_deasim("predict", str(film), *map(str, LOADING[:2] + RELAXATION[:1]), *geometry, "--json", str(out))
    assert r.returncode == 0, r.stderr
    rows = json.loads(out.read_text())
    assert [row["test"] for row in rows] == [LOADING[0].stem, LOADING[1].stem, RELAXATION[0].stem]
    assert set(rows[0]) == {"test", "rms_percent_of_peak", "peak_error_percent", "loop_area_error_percent"}
    assert rows[0]["loop_area_error_percent"] is not None and rows[2]["loop_area_error_percent"] is None

    # the constants drive the actuator: the FMU takes film.json as parameters
    with Actuator(params=film) as act:
        assert act.params["ogden.alpha1"] == doc["values"]["ogden.alpha1"]


@pytest.mark.parametrize("args, message", [
    (["--mode", "uniaxial", "--gauge-length", "80"], "the cross-section is missing"),
    (["--mode", "uniaxial", "--gauge-length", "80", "--area", "22", "--prestretch", "3"],
     "--prestretch 3 is out of range for a uniaxial test"),
    (["--mode", "uniaxial", "--gauge-length", "-1", "--area", "22"], r"--gauge-length -1 is out of range"),
    (["--mode", "uniaxial", "--gauge-length", "80", "--area", "22", "--prony", "5"], r"--prony 5 is out of range: allowed range is \[1, 4\]"),
])
def test_identify_refuses_bad_geometry_with_the_allowed_range(tmp_path, args, message):
    r = run_deasim("identify", str(RELAXATION[0]), *args, "--out", str(tmp_path / "f.json"), "--quiet")
    assert r.returncode == 2
    assert re.search(message, r.stderr), r.stderr





def test_a_film_json_drives_run_paper_design_and_sweep(tmp_path):
    """film.json (its "values") is --params to run, paper, design and sweep,
    and the FMU runs with it: `deasim run step-response` with an identified
    VHB film (both Ogden exponents positive) writes other results than with
    the defaults."""
    from deasim.cli import build_parser, command_params

    law = FilmLaw((2.2e5, 5.8e3), (0.94, 3.09), (0.62, 0.22), (1.06, 0.022))
    film = tmp_path / "film.json"
    film.write_text(json.dumps({"values": law.parameters(), "identification": {"mode": "uniaxial"}}))
    parser = build_parser()
    for argv in (["run", "step-response", "--params", str(film)], ["paper", "--params", str(film)],
                 ["sweep", "spec.json", "--out", "o", "--params", str(film)]):
        assert command_params(parser.parse_args(argv)) == law.parameters(), argv
    design = parser.parse_args(["design", "--out", "f.json", "--params", str(film)])
    assert load_parameters(design.params) == law.parameters()
    r = run_deasim("run", "step-response", "--params", str(film), "--out", str(tmp_path / "run"), "--quiet")
    assert r.returncode == 0, r.stderr
    r0 = run_deasim("run", "step-response", "--out", str(tmp_path / "run0"), "--quiet")
    assert r0.returncode == 0, r0.stderr
    csv_film, csv_default = (next((tmp_path / d).rglob("*.csv")).read_text() for d in ("run", "run0"))
    assert csv_film != csv_default
