"""Accuracy of the FMU against closed forms and independent formulations,
at tolerance 1e-9, each within 1e-6 of the output's range."""

from __future__ import annotations

import numpy as np
import pytest

import model_reference as ref
from deasim import Actuator, MotionProfile, VoltageProfile
from deasim.experiments.scenarios import work_cycle_profiles

TOL = 1e-9
ACC = 1e-6  # of the output's range


def assert_within_range(actual: np.ndarray, expected: np.ndarray, what: str, frac: float = ACC) -> float:
    rng = float(np.ptp(expected))
    err = float(np.max(np.abs(actual - expected)))
    assert err <= frac * rng, f"{what}: max error {err:.3g} exceeds {frac:g} of range {rng:.3g}"
    return err / rng


@pytest.fixture(scope="module")
def film_alone(fmu_path):
    with Actuator(fmu_path, tolerance=TOL, **{"frame.enabled": False}) as act:
        yield act


@pytest.mark.parametrize("x", [0.014, 0.036])
def test_rc_charging_after_voltage_step(film_alone, x):
    C = ref.capacitance(x)
    R_E, R_L = ref.p("elec.R_E"), ref.p("elec.R_L")
    tau = C * R_E * R_L / (R_E + R_L)
    V = 4000.0
    motion = MotionProfile(x).hold(10 * tau)
    res = film_alone.run(motion, VoltageProfile.constant(V), dt=tau / 20)
    t = res["time"]
    q_exact = C * V * R_L / (R_E + R_L) * (1 - np.exp(-t / tau))
    assert_within_range(res["q"], q_exact, "q")
    # the current is the charging current (V_B - V_DE)/R_E; at t = 0+ it is V/R_E
    i_exact = (V - q_exact / C) / R_E
    assert_within_range(res["i_B"][1:], i_exact[1:], "i_B")
    assert res["C_DE"][0] == pytest.approx(C, rel=1e-14)


def test_discharge_at_zero_volts(film_alone):
    x = 0.025
    C = ref.capacitance(x)
    R_E, R_L = ref.p("elec.R_E"), ref.p("elec.R_L")
    tau = C * R_E * R_L / (R_E + R_L)
    q0 = C * 3000.0 * R_L / (R_E + R_L)
    res = film_alone.run(MotionProfile(x).hold(8 * tau), VoltageProfile(3000.0).set(0.0, 0.0), dt=tau / 20)
    assert_within_range(res["q"], q0 * np.exp(-res["time"] / tau), "q discharge")


def test_prony_relaxation_after_stretch(fmu_path):
    """relaxed_at_start = false: stretched to x the instant before, then held:
    F_ve = z'y'/lambda sigma_e(lambda) g(t)."""
    x = 0.025
    with Actuator(fmu_path, tolerance=TOL, **{"frame.enabled": False, "film.relaxed_at_start": False}) as act:
        res = act.run(MotionProfile(x).hold(60.0), dt=0.05)
    lam = x / ref.p("film.x_ref")
    expected = ref.force_from_stress(x, ref.sigma_e(lam) * ref.g_relax(res["time"]))
    assert_within_range(res["F_ve"], expected, "F_ve relaxation")
    assert res["F_ve"][0] == pytest.approx(ref.force_from_stress(x, ref.sigma_e(lam)), rel=1e-12)


def test_stretch_jump_from_relaxed_state(film_alone):
    """A jump x1 -> x2 of a relaxed film: c0 sigma_e2 + sum c_i (sigma_e2 - sigma_e1) exp(-nu_i t)."""
    x1, x2 = 0.020, 0.030
    motion = MotionProfile(x1).step(x2).hold(40.0)
    res = film_alone.run(motion, dt=0.05)
    t = res["time"][1:]
    s1, s2 = ref.sigma_e(x1 / ref.p("film.x_ref")), ref.sigma_e(x2 / ref.p("film.x_ref"))
    c1, c2 = ref.p("prony.c1"), ref.p("prony.c2")
    sigma = (1 - c1 - c2) * s2 + (s2 - s1) * (c1 * np.exp(-ref.p("prony.nu1") * t) + c2 * np.exp(-ref.p("prony.nu2") * t))
    assert_within_range(res["F_ve"][1:], ref.force_from_stress(x2, sigma), "F_ve after jump")


def test_frame_force_is_virtual_work_of_joint_springs(raw):
    assert raw.init(inputs={"x": 0.014}) == 0
    xs = np.linspace(0.0125, 0.040, 56)
    fmu, expected = [], []
    for x in xs:
        raw.set_real({"x": float(x)})
        fmu.append(raw.get("F_s"))  # no step needed: outputs follow the inputs
        expected.append(ref.frame_force_virtual_work(float(x)))
    assert_within_range(np.array(fmu), np.array(expected), "F_s")
    raw.set_real({"x": 0.02})
    assert raw.get("U_s") == pytest.approx(ref.frame_energy(0.02), rel=1e-12)
    # near the shortest length the precompressed frame pushes outward: F_s < 0
    raw.set_real({"x": 0.014})
    assert raw.get("F_s") < 0


def test_frame_inertia_and_gravity(fmu_path, raw):
    assert raw.init(params={"g": 9.81}, inputs={"x": 0.02, "a": 0.0}) == 0
    f0 = raw.get("F_s")
    raw.set_real({"a": 2.0})
    m = ref.p("frame.m_s") + ref.p("film.m_eq")
    assert raw.get("F_s") - f0 == pytest.approx(m * 2.0, rel=1e-12)
    assert f0 == pytest.approx(ref.frame_force_virtual_work(0.02) + m * 9.81, rel=1e-7)


def test_maxwell_force_is_eps_E_squared_times_cross_section(film_alone):
    motion = MotionProfile(0.014).ramp(0.036, 2e-3)
    res = film_alone.run(motion, VoltageProfile.constant(4000.0), dt=0.05)
    eps = ref.EPS0 * ref.p("film.eps_r")
    cross = res["z"] * ref.p("film.lambda_p") * ref.p("film.y_ref")
    assert_within_range(res["F_em"], -eps * res["E_field"] ** 2 * cross, "F_em vs eps E^2 A")
    # eq. (7) from the charge
    x, q = res["x"], res["q"]
    eq7 = -ref.p("film.x_ref") * ref.p("film.z_ref") * q**2 / (
        eps * ref.p("film.lambda_p") * ref.p("film.lambda_p") * ref.p("film.y_ref") * x**3)
    assert_within_range(res["F_em"], eq7, "F_em vs eq. 7")
    assert np.all(res["F_em"] <= 0)


def test_energy_balance_over_work_cycle(fmu_path):
    motion, volts, _ = work_cycle_profiles(0.8e-3, 4000.0)
    with Actuator(fmu_path, tolerance=TOL) as act:
        res = act.run(motion, volts, dt=0.01)
    E_B = res["E_B"][-1]
    dW = res["W_es"][-1] - res["W_es"][0]
    rhs = res["E_RE"][-1] + res["E_RL"][-1] + dW + res["W_em"][-1]
    assert E_B > 0
    assert abs(E_B - rhs) <= 1e-6 * E_B, f"source {E_B} vs losses + stored + work {rhs}"
    # the balance holds at every communication point, not only at the end
    lhs_t = res["E_B"]
    rhs_t = res["E_RE"] + res["E_RL"] + (res["W_es"] - res["W_es"][0]) + res["W_em"]
    assert np.max(np.abs(lhs_t - rhs_t)) <= 1e-6 * E_B
    # the work integral agrees with a quadrature of -F_em v from the samples
    w_trapz = np.trapezoid(-res["F_em"] * res["v"], res["time"])
    assert res["W_em"][-1] == pytest.approx(w_trapz, rel=1e-3)


def test_same_outputs_at_1ms_and_250ms_steps(fmu_path):
    motion, volts, _ = work_cycle_profiles(0.8e-3, 4000.0)
    with Actuator(fmu_path, tolerance=TOL) as act:
        fine = act.run(motion, volts, dt=0.001)
        coarse = act.run(motion, volts, dt=0.25)
    idx = np.searchsorted(fine["time"], coarse["time"] - 1e-9)
    np.testing.assert_allclose(fine["time"][idx], coarse["time"], rtol=0, atol=1e-9)
    checked = 0
    for name in coarse.names:
        if name == "time":
            continue
        a, b = fine[name][idx], coarse[name]
        rng = max(float(np.ptp(fine[name])), 1e-300)
        assert np.max(np.abs(a - b)) <= ACC * rng, f"{name}: step sizes disagree by {np.max(np.abs(a - b)) / rng:.2g} of range"
        checked += 1
    assert checked >= 20


@pytest.mark.parametrize("z_ref", [0.015, 0.0005, 1.5e-6], ids=["C~0.1nF", "C~3nF", "C~1uF"])
def test_rc_accuracy_holds_across_capacitance_scales(fmu_path, z_ref):
    o = {"film.z_ref": z_ref}
    x = 0.025
    C = ref.capacitance(x, o)
    R_E, R_L = ref.p("elec.R_E"), ref.p("elec.R_L")
    tau = C * R_E * R_L / (R_E + R_L)
    with Actuator(fmu_path, tolerance=TOL, **{"frame.enabled": False, "film.z_ref": z_ref}) as act:
        res = act.run(MotionProfile(x).hold(10 * tau), VoltageProfile.constant(100.0), dt=tau / 20)
    q_exact = C * 100.0 * R_L / (R_E + R_L) * (1 - np.exp(-res["time"] / tau))
    assert_within_range(res["q"], q_exact, f"q at C = {C:.3g} F")


@pytest.mark.parametrize("mu_scale", [0.01, 1.0, 30.0], ids=["kPa", "100kPa", "MPa"])
def test_prony_accuracy_holds_across_stress_scales(fmu_path, mu_scale):
    o = {"ogden.mu1": ref.p("ogden.mu1") * mu_scale, "ogden.mu2": ref.p("ogden.mu2") * mu_scale}
    x = 0.030
    with Actuator(fmu_path, tolerance=TOL, **{"frame.enabled": False, "film.relaxed_at_start": False}, **o) as act:
        res = act.run(MotionProfile(x).hold(30.0), dt=0.05)
    lam = x / ref.p("film.x_ref")
    expected = ref.force_from_stress(x, ref.sigma_e(lam, o) * ref.g_relax(res["time"]))
    assert_within_range(res["F_ve"], expected, f"F_ve with sigma_e = {ref.sigma_e(lam, o):.3g} Pa")
