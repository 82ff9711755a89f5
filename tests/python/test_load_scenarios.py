"""The harness on the load FMU: free stroke, lift, blocked force (against
the closed form of the Maxwell force), position control (limits, slew rate,
the set point held), the co-simulation with a second FMU in two masters
(first-order coupling error, libcosim's extra delay), and the command line
writing every figure."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from deasim.runtime.load import LoadActuator
from deasim.experiments.load_scenarios import LOAD_SCENARIOS, blocked_force, free_stroke, lift, position_control
from deasim.experiments.scenarios import MM


@pytest.fixture(scope="module")
def act(load_fmu_path):
    with LoadActuator(load_fmu_path, tolerance=1e-9) as a:
        yield a


def test_the_stroke_grows_with_the_voltage_and_comes_back(act):
    out = free_stroke(act, voltages=(2000.0, 4000.0, 6000.0), t_end=2.5)
    s = out.summary["runs"]
    strokes = [s[k]["stroke_mm"] for k in ("2000", "4000", "6000")]
    fast = [s[k]["stroke_after_50ms_mm"] for k in ("2000", "4000", "6000")]
    assert 0.0 < strokes[0] < strokes[1] < strokes[2]
    assert 0.0 < fast[0] < fast[1] < fast[2] and all(f < t for f, t in zip(fast, strokes))
    # the fast (elastic) part follows the Maxwell pressure, V^2, within the film's nonlinearity
    assert fast[1] / fast[0] == pytest.approx(4.0, rel=0.25)
    assert all(abs(s[k]["return_mm"]) < 0.25 * s[k]["stroke_mm"] for k in s)
    assert all(s[k]["min_F_f_N"] > 0.0 and s[k]["warnings"] == 0 for k in s)
    # the run starts at rest on the 0 V equilibrium
    r = out.runs["2000"]
    assert np.max(np.abs(r["x"][r["time"] < 0.1] - r["x"][0])) < 1e-9


def test_a_heavier_weight_is_lifted_less(act):
    out = lift(act, masses=(0.05, 0.2, 0.4), t_end=2.0)
    s = out.summary["runs"]
    lifts = [s[k]["lift_mm"] for k in ("0.05", "0.2", "0.4")]
    assert lifts[0] > lifts[1] > lifts[2] > 0.0
    # before the switch-off the weight rests on the outer stop
    r = out.runs["0.2"]
    before = r["time"] < 0.1
    assert np.all(r["x"][before] == act.parameter_value("stop.x_max")) and np.all(r["F_stop"][before] < 0.0)


def test_the_blocked_force_is_the_maxwell_force_of_the_steady_charge(act):
    out = blocked_force(act, positions=(20 * MM, 30 * MM), voltages=(0.0, 2000.0, 4000.0, 6000.0), hold=0.5)
    R_E, R_L = act.parameter_value("elec.R_E"), act.parameter_value("elec.R_L")
    k = R_L / (R_E + R_L)
    for label, r in out.runs.items():
        x = float(label) * MM
        assert np.all(r["x"] == x) and np.all(r["v"] == 0.0)
        C = float(r["C_DE"][0])
        p = out.summary["positions"][label]
        for V, F in zip(p["voltages_V"], p["blocked_force_N"]):
            # x is fixed, so the film's viscoelastic force does not change with the
            # voltage: the blocked force is F_em = -q^2 / (C x) with q = k C V (eq. 7)
            assert F == pytest.approx(-(k * V) ** 2 * C / x, rel=1e-6, abs=1e-9)


def test_the_controller_holds_the_set_point_within_its_limits(act):
    out = position_control(act, t_end=4.0, setpoints=((3.0, 27 * MM),))
    r = out.runs["control"]
    V = r["V_B"]
    assert np.all((V >= 0.0) & (V <= out.summary["V_max_V"]))
    assert np.max(np.abs(np.diff(V))) <= out.summary["slew_V_per_s"] * 1e-3 * (1 + 1e-9)
    for t_end_of_hold in (0.99, 1.99, 2.99):  # after each step of the load
        k = int(np.searchsorted(r["time"], t_end_of_hold))
        assert abs(r["x"][k] - r["x_set"][k]) < 50e-6, (t_end_of_hold, r["x"][k], r["x_set"][k])
    # a second after the set point moved by 2 mm, within 10 % of the move
    k = int(np.searchsorted(r["time"], 3.99))
    assert abs(r["x"][k] - r["x_set"][k]) < 0.2e-3
    # the disturbances did move it: the controller acted
    assert out.summary["events"]["1"]["peak_error_mm"] > 0.1


def test_cosimulation_with_a_second_fmu_converges_at_first_order(load_fmu_path):
    pytest.importorskip("libcosimpy")
    from deasim.tools.cosim import cosim

    out = cosim(steps=(5e-4, 1e-3, 2e-3, 1e-2))
    e = out.summary["errors"]
    for master in ("fmpy", "libcosim"):
        ratio = e["0.001"][master]["x"] / e["0.0005"][master]["x"]
        assert 1.5 < ratio < 3.0, (master, ratio)  # first order: halving h halves the error
        assert e["0.01"][master]["x"] > 10 * e["0.001"][master]["x"]
    # libcosim's fixed-step algorithm adds a step of delay to the force
    assert e["0.001"]["libcosim"]["x"] > 2 * e["0.001"]["fmpy"]["x"]
    assert e["0.001"]["fmpy"]["x"] < 0.05


@pytest.mark.parametrize("name", list(LOAD_SCENARIOS))
def test_every_load_scenario_runs_from_the_command_line_with_its_figures(name, tmp_path):
    out = subprocess.run([sys.executable, "-m", "deasim", "run", name, "--out", str(tmp_path), "--quiet"],
                         capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / f"{name}.csv").stat().st_size > 0
    assert (tmp_path / f"{name}_summary.json").exists()
    pngs = list(tmp_path.glob("*.png"))
    assert pngs and all(p.stat().st_size > 10_000 for p in pngs)
