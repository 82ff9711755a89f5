"""ConstantForceDEA_Load, the actuator driving a load: its package, its
consistency with the position-driven FMU (F_a equals the applied force
along the load FMU's own motion), small oscillations against the
linearisation, the energy balance with impacts on the stops, the static
equilibrium on the quasi-static curve, loads beyond the reach held by the
stops, bad parameters, Model Exchange and FMI 3 against FMI 2
Co-Simulation, directional derivatives and state round trips."""

from __future__ import annotations


import numpy as np
import pytest
from fmpy import read_model_description
from scipy.optimize import brentq, curve_fit

from deasim.runtime.load import ForceProfile, LoadActuator
from deasim.runtime.model_exchange import InputPoint, run_model_exchange
from deasim.runtime.profiles import VoltageProfile
from fmi_driver import INTERFACES, OK, WARNING, Driver, check_directional_derivatives, fmu_for

LOAD_ONLY = ("x_start", "load.m", "load.k", "load.x0", "load.c", "load.F0", "stop.x_min", "stop.x_max", "stop.e")
FILM_OUTPUTS = ("F_a", "F_f", "F_ve", "F_em", "F_s", "q", "V_DE", "i_B", "C_DE", "lambda", "E_field")
ENERGIES = ("E_B", "W_ext", "E_RE", "E_RL", "W_es", "W_ve", "U_s", "E_kin", "U_load", "E_damp", "E_impact")


def film_params(params: dict) -> dict:
    return {k: v for k, v in params.items() if k not in LOAD_ONLY}


def balance(r) -> tuple[float, float]:
    """E_B + W_ext against everything it becomes, relative to the largest term."""
    supplied = r["E_B"] + r["W_ext"]
    spent = (r["E_RE"] + r["E_RL"] + r["E_damp"] + r["E_impact"] + r["W_ve"]
             + (r["W_es"] - r["W_es"][0]) + (r["U_s"] - r["U_s"][0]) + (r["E_kin"] - r["E_kin"][0])
             + (r["U_load"] - r["U_load"][0]))
    scale = max(float(np.max(np.abs(r[n] - r[n][0]))) for n in ENERGIES)
    return float(np.max(np.abs(supplied - spent))) / scale, scale


def unit_of(v) -> str | None:
    return v.unit or (v.declaredType.unit if v.declaredType is not None else None)


# -- the package -------------------------------------------------------------------------------


@pytest.mark.parametrize("interface", ["fmi2-cs", "fmi3-cs"])
def test_the_load_fmu_has_every_interface_and_the_first_fmus_outputs(load_fmu_path, fmu_path, interface):
    """(fmpy's validation, the exports and the libraries each binary needs:
    test_platforms.py, for every FMU of the list)"""
    md = read_model_description(str(fmu_for(interface, load_fmu_path)))
    assert md.coSimulation.modelIdentifier == md.modelExchange.modelIdentifier == "ConstantForceDEA_Load"
    assert md.numberOfEventIndicators == 2
    load = {v.name: v for v in md.modelVariables}
    first = {v.name: v for v in read_model_description(str(fmu_for(interface, fmu_path))).modelVariables}
    assert {n for n, v in load.items() if v.causality == "input"} == {"V_B", "F_ext"}
    for name in ("x", "v", "a", "F_stop") + ENERGIES:
        assert load[name].causality == "output", name
    for name, v in first.items():
        if v.causality in ("output", "parameter"):
            assert name in load and load[name].causality == v.causality, name
            assert unit_of(load[name]) == unit_of(v), name
            assert load[name].start == v.start, name
    for name in LOAD_ONLY:
        assert load[name].causality == "parameter", name


# -- consistency with the position-driven FMU ----------------------------------------------------


def test_fed_the_load_fmus_motion_the_position_fmu_gives_the_applied_force(load_fmu_path, fmu_path):
    params = {"load.m": 0.02, "load.k": 40.0, "load.x0": 0.030, "load.c": 1.0, "load.F0": 2.0, "g": 9.81,
              "x_start": 0.022}
    volts = VoltageProfile(0.0).set(0.05, 4000.0)
    for k in range(8):  # a square wave 0 / 5 kV from 0.2 s, period 0.2 s
        volts.set(0.2 + 0.1 * k, 5000.0 if k % 2 == 0 else 0.0)
    F_ext = lambda t: 0.4 * np.sin(2 * np.pi * 3.0 * t)  # noqa: E731
    # the position FMU follows x + v tau + a tau^2 / 2 over each step: where a
    # changes within a step (the Maxwell force's 0.1 ms rise after a switch)
    # its charge sees a slightly different path, an error that falls as h^3.6
    # (6e-3 N at 1 ms, 4e-5 N at 0.25 ms): 0.1 ms steps make it negligible
    dt, n = 1e-4, 10000
    load, pos = Driver(load_fmu_path, "fmi2-cs"), Driver(fmu_path, "fmi2-cs")
    try:
        assert load.init(params=params, inputs={"V_B": 0.0, "F_ext": 0.0}, tol=1e-10) == OK
        assert pos.init(params=film_params(params), inputs={"x": params["x_start"], "V_B": 0.0}, tol=1e-10) == OK
        got, want, F_prev = [], [], 0.0
        for k in range(n):
            t = k * dt
            x, v, a, F_stop, F_load = load.get_real(["x", "v", "a", "F_stop", "F_load"])
            Vk, Fk = volts.value(t), float(F_ext(t))
            assert pos.set_real({"x": x, "v": v, "a": a, "V_B": Vk}) == OK
            got.append(pos.get("F_a"))
            # the outward force applied to the platform, less the load's inertia and weight
            want.append(F_prev + F_load + F_stop - params["load.m"] * (a + params["g"]))
            assert load.set_real({"V_B": Vk, "F_ext": Fk}) == OK
            assert load.step(t, dt, tol=1e-10) == OK and pos.step(t, dt, tol=1e-10) == OK
            F_prev = Fk
        got, want = np.array(got), np.array(want)
        worst = float(np.max(np.abs(got - want))) / float(np.ptp(got))
        print(f"F_a of the position FMU against the applied force: worst {worst:.2g} of its range "
              f"({np.ptp(got):.3g} N)")
        assert np.ptp(got) > 1.0
        assert worst <= 1e-6
    finally:
        load.free()
        pos.free()


# -- small oscillations about an equilibrium ------------------------------------------------------


def equilibrium_params(fmu_path, V: float = 4000.0, x: float = 0.025) -> dict:
    """A load that holds the relaxed film at x: load.F0 = F_a(x) of the position FMU at rest there."""
    drv = Driver(fmu_path, "fmi2-cs")
    try:
        assert drv.init(inputs={"x": x, "V_B": V}) == OK
        F = drv.get("F_a")
    finally:
        drv.free()
    return {"x_start": x, "load.F0": F, "load.k": 200.0, "load.x0": x, "load.c": 0.3, "load.m": 0.02}


def test_small_oscillations_have_the_frequency_and_decay_of_the_linearisation(load_fmu_path, fmu_path):
    V, dF = 4000.0, 0.01
    params = equilibrium_params(fmu_path, V)
    # the linearisation: the Model Exchange Jacobian from the directional derivatives
    me = Driver(load_fmu_path, "fmi2-me")
    try:
        assert me.init(params=params, inputs={"V_B": V, "F_ext": dF}) == OK
        eig = np.linalg.eigvals(me.jacobian())
    finally:
        me.free()
    pair = eig[np.argmax(eig.imag)]
    omega_lin, sigma_lin = float(pair.imag), float(-pair.real)
    # an independent estimate: the position FMU's stiffness dF_a/dx at constant
    # voltage (the 0.3 ms RC time is short against the 36 ms period, so the
    # charge follows k C_DE(x) V_B): the partial at the held charge (its
    # Model Exchange state) plus dF_a/dq times dq/dx = k V_B dC_DE/dx
    pos = Driver(fmu_path, "fmi2-me")
    try:
        assert pos.init(inputs={"x": params["x_start"], "V_B": V}) == OK
        md = {v.name: v.start for v in pos.md.modelVariables}
        k_div = float(md["elec.R_L"]) / (float(md["elec.R_E"]) + float(md["elec.R_L"]))
        dq_dx = k_div * V * float(pos.dd(["C_DE"], ["x"], [1.0])[0])
        K = float(pos.dd(["F_a"], ["x"], [1.0])[0]) + float(pos.dd(["F_a"], ["state.q"], [1.0])[0]) * dq_dx
    finally:
        pos.free()
    mass = float(md["frame.m_s"]) + float(md["film.m_eq"]) + params["load.m"]
    sigma_c = params["load.c"] / (2 * mass)
    omega_indep = np.sqrt((K + params["load.k"]) / mass - sigma_c**2)
    # the simulated response to a step of F_ext
    with LoadActuator(load_fmu_path, tolerance=1e-10, **params) as act:
        r = act.run(0.4, voltage=V, force=ForceProfile(dF), dt=2e-4, outputs=["x"])
    t, x = r["time"], r["x"] - params["x_start"]

    def model(t, b0, b1, A, s, w, phi):
        return b0 + b1 * t + A * np.exp(-s * t) * np.cos(w * t + phi)

    p0 = [dF / (K + params["load.k"]), 0.0, -dF / (K + params["load.k"]), sigma_lin, omega_lin, 0.0]
    fit, _ = curve_fit(model, t, x, p0=p0, maxfev=20000)
    sigma_sim, omega_sim = fit[3], fit[4]
    print(f"omega: simulated {omega_sim:.6g}, linearisation {omega_lin:.6g}, stiffness and mass {omega_indep:.6g} rad/s;"
          f" decay: simulated {sigma_sim:.6g}, linearisation {sigma_lin:.6g}, c/2M {sigma_c:.6g} 1/s")
    assert omega_sim == pytest.approx(omega_lin, rel=0.01)
    assert sigma_sim == pytest.approx(sigma_lin, rel=0.01)
    assert omega_sim == pytest.approx(omega_indep, rel=0.01)
    assert np.max(np.abs(x - model(t, *fit))) <= 0.02 * np.max(np.abs(x))


# -- the energy balance with the stops hit -------------------------------------------------------


@pytest.mark.parametrize("e", [0.0, 0.6])
def test_the_energy_balance_closes_with_impacts_on_the_stops(load_fmu_path, e):
    params = {"load.m": 0.02, "load.c": 0.05, "load.F0": 1.0, "stop.e": e, "x_start": 0.020, "stop.x_min": 0.018,
              "stop.x_max": 0.026}
    volts = VoltageProfile(0.0)
    for k in range(6):
        volts.set(0.05 + 0.2 * k, 6000.0 if k % 2 == 0 else 0.0)
    with LoadActuator(load_fmu_path, tolerance=1e-9, **params) as act:
        r = act.run(1.25, voltage=volts, force=lambda t: 0.3 * np.sin(7.0 * t), dt=1e-3)
    lo, hi = act.parameter_value("stop.x_min"), act.parameter_value("stop.x_max")
    impacts = np.diff(r["E_impact"]) > 0.0
    assert (impacts & (r["x"][1:] < lo + 0.25 * (hi - lo))).any(), "the run must hit stop.x_min"
    assert (impacts & (r["x"][1:] > hi - 0.25 * (hi - lo))).any(), "the run must hit stop.x_max"
    at_min, at_max = r["x"] == lo, r["x"] == hi
    assert np.all(r["F_stop"][at_min & (r["v"] == 0)] >= 0.0) and np.all(r["F_stop"][at_max & (r["v"] == 0)] <= 0.0)
    assert np.all((r["x"] >= lo) & (r["x"] <= hi))
    worst, scale = balance(r)
    print(f"e = {e}: energy balance {worst:.2g} of the largest term ({scale:.3g} J), "
          f"E_impact {r['E_impact'][-1]:.3g} J")
    assert worst <= 1e-6


# -- the static equilibrium ----------------------------------------------------------------------


def test_a_constant_load_settles_on_the_quasi_static_curve(load_fmu_path, fmu_path):
    V = 6000.0
    params = {"load.k": 100.0, "load.x0": 0.030, "load.c": 3.0, "x_start": 0.016}
    F_ext = 0.1
    with LoadActuator(load_fmu_path, tolerance=1e-9, **params) as act:
        # the film creeps under a constant force with a time constant of about 11 s
        # (longer than its slowest relaxation, 1 / prony.nu2 = 5.6 s): 300 s
        r = act.run(300.0, voltage=V, force=F_ext, dt=0.25, outputs=["x", "v", "F_a", "F_load", "F_stop"])
    x_end = float(r["x"][-1])
    assert abs(r["v"][-1]) < 1e-9 and r["F_stop"][-1] == 0.0
    drv = Driver(fmu_path, "fmi2-cs")

    def imbalance(x: float) -> float:
        # the relaxed film at rest at x (the position FMU's quasi-static curve) against the load
        drv.reset()
        assert drv.init(inputs={"x": x, "V_B": V}) == OK
        return drv.get("F_a") - (F_ext + params["load.k"] * (params["load.x0"] - x))

    try:
        x_star = brentq(imbalance, x_end - 2e-3, x_end + 2e-3, xtol=1e-13)
    finally:
        drv.free()
    print(f"settled at {x_end * 1e3:.9f} mm, quasi-static equilibrium {x_star * 1e3:.9f} mm")
    assert abs(x_end - x_star) <= 1e-6 * (0.038 - 0.012)


# -- beyond the reach, and bad parameters ---------------------------------------------------------


@pytest.mark.parametrize("F_ext", [1e3, -60.0, 1e6, -1e6])
def test_a_load_beyond_the_reach_is_held_by_the_stops(load_fmu_path, F_ext):
    # the outer stop just inside the frame's usable reach
    params = {"stop.x_max": 0.1129, "stop.e": 0.3}
    with LoadActuator(load_fmu_path, tolerance=1e-8, **params) as act:
        r = act.run(0.5, voltage=VoltageProfile(0.0).set(0.1, 6000.0), force=ForceProfile(0.0).set(0.02, F_ext),
                    dt=1e-3)
        lo, hi = act.parameter_value("stop.x_min"), act.parameter_value("stop.x_max")
    assert all(np.all(np.isfinite(r[n])) for n in r.names)
    assert np.all((r["x"] >= lo) & (r["x"] <= hi))
    end = hi if F_ext > 0 else lo
    assert r["x"][-1] == end and r["v"][-1] == 0.0 and r["a"][-1] == 0.0
    # at rest the stop takes what the film, the frame and the load do not
    assert r["F_stop"][-1] == pytest.approx(-(F_ext - r["F_a"][-1]) , rel=1e-9, abs=1e-9 * abs(F_ext))


@pytest.mark.parametrize("params, fragment", [
    ({"stop.x_max": 0.2}, "stop.x_max = 0.2 m is out of range: the frame"),
    ({"stop.x_min": 0.03, "stop.x_max": 0.02, "x_start": 0.025}, "allowed range is stop.x_min <= stop.x_max"),
    ({"x_start": 0.05}, "x_start = 0.05 m is out of range: the platform starts between the stops"),
    ({"stop.e": 1.5}, "stop.e = 1.5 is out of range"),
    ({"load.m": -1.0}, "load.m = -1 is out of range"),
    ({"load.k": 1e305, "load.x0": -1e5}, "load.k = 1e+305 N/m"),
])
def test_bad_load_parameters_are_refused_with_their_range(load_fmu_path, params, fragment):
    drv = Driver(load_fmu_path, "fmi2-cs")
    try:
        st = drv.init(params=params)
        assert st >= 3
        assert any(fragment in m for m in drv.messages(3)), drv.messages()
    finally:
        drv.free()


# -- the interfaces ----------------------------------------------------------------------------------


def stop_hitting_run(act_params: dict | None = None):
    params = {"load.m": 0.02, "load.c": 0.05, "load.F0": 1.0, "stop.e": 0.5, "x_start": 0.020, "stop.x_min": 0.018,
              "stop.x_max": 0.026} | (act_params or {})
    volts = VoltageProfile(0.0).set(0.05, 6000.0).set(0.45, 0.0)
    return params, volts


def test_fmi3_co_simulation_of_the_load_equals_fmi2_bit_for_bit(load_fmu_path):
    params, volts = stop_hitting_run()
    runs = []
    for fmi in (2, 3):
        with LoadActuator(fmu_for(f"fmi{fmi}-cs", load_fmu_path), tolerance=1e-9, **params) as act:
            runs.append(act.run(0.8, voltage=volts, force=lambda t: 0.2 * np.sin(5 * t), dt=2e-3))
    for n in runs[0].names:
        assert np.array_equal(runs[0][n], runs[1][n]), n


@pytest.mark.parametrize("interface", ["fmi2-me", "fmi3-me"])
def test_model_exchange_of_the_load_reproduces_co_simulation_with_impacts(load_fmu_path, interface):
    params, volts = stop_hitting_run()
    dt, t_end = 2e-3, 0.8
    with LoadActuator(load_fmu_path, tolerance=1e-10, **params) as act:
        cs = act.run(t_end, voltage=volts, dt=dt)
        outs = [n for n in act.outputs]
    grid = cs["time"]
    rows, _ = run_model_exchange(fmu_for(interface, load_fmu_path), params, 1e-10, grid, ("V_B", "F_ext"),
                                 (0.0, 0.0), lambda k: InputPoint((volts.value(float(grid[k])), 0.0),
                                                                  event=float(grid[k]) in volts.breakpoints()), outs)
    worst = {n: float(np.max(np.abs(rows[:, j] - cs[n]))) / max(float(np.ptp(cs[n])), 1e-300)
             for j, n in enumerate(outs)}
    name = max(worst, key=worst.get)
    print(f"{interface}: worst {name} {worst[name]:.2g} of its range; E_impact {cs['E_impact'][-1]:.3g} J")
    assert cs["E_impact"][-1] > 0.0
    assert worst[name] <= 1e-5


@pytest.mark.parametrize("interface", INTERFACES)
def test_load_directional_derivatives_are_the_finite_differences_and_agree_with_model_structure(load_fmu_path,
                                                                                                 interface):
    drv = Driver(load_fmu_path, interface)
    try:
        assert drv.init(params={"load.m": 0.02, "load.k": 50.0, "load.x0": 0.03, "load.c": 0.3, "load.F0": 1.0},
                        inputs={"V_B": 3000.0, "F_ext": 0.1}) == OK
        t = 0.0
        for k in range(5):  # moving, charged, relaxing: a free point
            assert drv.set_real({"V_B": 3000.0 + 300.0 * k, "F_ext": 0.1 * k}) == OK
            assert drv.step(t, 0.01) in (OK, WARNING)
            t += 0.01
        assert abs(drv.get("v")) > 1e-4 and drv.get("F_stop") == 0.0
        checked = check_directional_derivatives(drv, {"V_B": 1.0, "F_ext": 1e-4}.__getitem__, every_declared_live=False)
        print(f"{interface}: {checked} declared pairs agree with central differences")
        assert checked >= (90 if drv.me else 5)
    finally:
        drv.free()


@pytest.mark.parametrize("interface", ["fmi2-cs", "fmi3-cs"])
def test_a_restored_state_continues_bit_for_bit_across_impacts(load_fmu_path, interface):
    params, volts = stop_hitting_run()
    drv = Driver(load_fmu_path, interface)
    names = ["x", "v", "a", "F_stop", "F_a", "E_impact", "E_B"]
    try:
        assert drv.init(params=params, inputs={"V_B": 0.0, "F_ext": 0.0}) == OK

        def go(t0: float, n: int) -> list[list[float]]:
            rows, t = [], t0
            for _ in range(n):
                assert drv.set_real({"V_B": volts.value(t), "F_ext": 0.0}) == OK
                assert drv.step(t, 5e-3) in (OK, WARNING)
                t += 5e-3
                rows.append(drv.get_real(names))
            return rows

        go(0.0, 40)
        snap = drv.get_state()
        blob = drv.serialize(snap)
        ahead = go(0.2, 80)
        assert drv.set_state(snap) == OK
        again = go(0.2, 80)
        st, restored = drv.deserialize(blob)
        assert st == OK and drv.set_state(restored) == OK
        third = go(0.2, 80)
        assert ahead == again == third
        assert ahead[-1][names.index("E_impact")] > 0.0
    finally:
        drv.free()
