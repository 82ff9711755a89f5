"""Model Exchange in stock fmpy: `simulate_fmu(fmi_type="ModelExchange")` with
its default settings (no patch, no raised step limit) runs the seed's work
cycles and ramp-hold tests fed ordinary input tables, and agrees with fmpy's
Co-Simulation fed the same table.

How fmpy feeds a table (fmpy.simulation.Input): at each communication point
it sets the inputs interpolated there; in Model Exchange its CVODE then
integrates to the next point (the FMU follows x + v tau + a tau^2 / 2 from the
instant they are set, V_B held), stepping past it and interpolating back; an
input discontinuity restarts the solver only at a repeated-time row (an input
event) or when the FMU asks (a step event, which it does when inputs jump
after the solver has evaluated past them).  Co-Simulation sets the same
inputs at the same points and steps.

What the interpolation implies: both follow the same polynomial over each
communication interval, so away from the table's discontinuities they differ
by the solvers' tolerances alone.  At the first point after a discontinuity
of the table (a jump of V_B, of the acceleration or of the velocity between
two points), Co-Simulation reports the end of the step it was fed (x
extrapolated from the last point, V_B and a held), Model Exchange the
outputs at the inputs set at that point: they differ by
sum_u |d y / d u| |u_CS - u_table| over u = x, a, V_B, with the partials the
FMU's own directional derivatives at that point (the states held) and the
input differences computed exactly from the table.  That is the bound for
those points; elsewhere the outputs agree to 1e-5 of their range (or
magnitude, if larger) at rtol <= 1e-8, and to 100 rtol at looser ones (BDF's
global error for a per-step tolerance).
The source current i_B = (V_B - q / C_DE) / R_E is a small difference of the
source and film voltages: the charge's own difference, divided by C_DE R_E,
is added to its bound, so that the test checks that the charge explains it.

FMI 2.0.4, 3.2.3 (Model Exchange: inputs set in Continuous-Time Mode, the
environment handles events), FMI 3.0, 3.2 (the same for fmi3).
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu

from deasim.runtime.profiles import MotionProfile, VoltageProfile
from deasim.experiments.scenarios import ramp_hold_motion, work_cycle_profiles
from fmi_driver import OK, Driver, fmu_for
from test_one_core_four_interfaces import random_acceleration

MM = 1e-3
ROW = 1e-3  # the tables' sampling interval
COMPARED = ("F_f", "F_a", "F_ve", "F_em", "q", "i_B")
STATES = ("state.q", "state.h1", "state.h2")
HISTORY_RATES = ("der(state.h1)", "der(state.h2)")
EXPLORE = bool(os.environ.get("DEASIM_EXPLORE"))


def _work(voltage: float) -> tuple[MotionProfile, VoltageProfile, dict]:
    motion, volts, _ = work_cycle_profiles(0.8 * MM, voltage)
    return motion, volts, {}


def _ramp_hold(speed_mm_s: float) -> tuple[MotionProfile, VoltageProfile, dict]:
    return ramp_hold_motion(speed_mm_s * MM), VoltageProfile(4000.0), {"frame.enabled": False}


CASES = {
    "random-acceleration": lambda: (*random_acceleration(), {}),
    "work-cycle-4kV": lambda: _work(4000.0),
    "work-cycle-6kV": lambda: _work(6000.0),
    "ramp-hold-1mm/s": lambda: _ramp_hold(1.0),
    "ramp-hold-10mm/s": lambda: _ramp_hold(10.0),
}
if EXPLORE:  # every speed of the seed's ramp-hold test
    CASES.update({f"ramp-hold-{s:g}mm/s": (lambda s=s: _ramp_hold(s)) for s in (0.1, 0.5, 5.0)})


def table(motion: MotionProfile, volts: VoltageProfile, t0: float, t1: float, events: bool) -> np.ndarray:
    """Rows every ROW from t0 to t1 of V_B, x, v, a; with `events`, a repeated
    time (left value, then right) at each breakpoint of the motion and the
    voltage, otherwise plain samples (jumps of V_B and a between rows)."""
    # on a grid of nanoseconds, so that a breakpoint and a row that differ by
    # rounding are one time
    times = [round(t0 + k * ROW, 9) for k in range(int(round((t1 - t0) / ROW)) + 1)]
    exact = {round(b, 9): b for b in set(motion.breakpoints()) | set(volts.breakpoints()) if t0 < b < t1} \
        if events else {}
    rows = []
    for t in sorted(set(times) | set(exact)):
        if t in exact:
            b = exact[t]
            rows.append((t, volts.value_before(b), *motion.state_before(b)))
            rows.append((t, volts.value(b), *motion.state(b)))
        else:
            rows.append((t, volts.value(t), *motion.state(t)))
    return np.array(rows, dtype=[("time", float), ("V_B", float), ("x", float), ("v", float), ("a", float)])


def windows(motion: MotionProfile, volts: VoltageProfile, dt: float) -> list[tuple[float, float]]:
    """The whole run at 10 ms; at 1 ms (ten times the work of the same run)
    the stretches around the discontinuities, where the two interfaces can
    differ at all: the voltage switches and the velocity's corners."""
    end = max(motion.end_time, max(volts.breakpoints(), default=0.0))
    if dt >= 1e-2 or EXPLORE or end <= 10.0:
        return [(0.0, end)]
    t_open = motion.segments[2].t1 if len(motion.segments) > 2 else end
    spans = [(0.0, min(1.2, end))]
    if t_open - 0.6 > 1.2:
        spans.append((round(t_open - 0.6, 3), round(min(end, t_open + 0.8), 3)))
    return spans


def interp(tab: np.ndarray, t: float, name: str) -> float:
    """fmpy's interpolation of a table column (right value at a repeated time)."""
    ts = tab["time"]
    i = int(np.searchsorted(ts, t, side="right"))
    if i == 0:
        return float(tab[name][0])
    if i >= len(ts):
        return float(tab[name][-1])
    if math.isclose(ts[i - 1], t, rel_tol=0, abs_tol=1e-12):
        return float(tab[name][i - 1])
    w = (t - ts[i - 1]) / (ts[i] - ts[i - 1])
    return float(tab[name][i - 1] * (1 - w) + tab[name][i] * w)


def last_per_time(res: np.ndarray) -> np.ndarray:
    """fmpy records an event's time twice (before and after): keep the last."""
    t = res["time"]
    return res[np.r_[t[1:] != t[:-1], True]]


def step_events(res: np.ndarray) -> int:
    """The events of fmpy's Model Exchange run: the times it recorded twice."""
    t = res["time"]
    return int(np.sum(t[1:] == t[:-1]))


def run_both(fmu: Path, tab: np.ndarray, t0: float, t1: float, dt: float, rtol: float,
             params: dict) -> tuple[np.ndarray, np.ndarray, float, float, int]:
    kw = dict(start_time=t0, stop_time=t1, output_interval=dt, input=tab, relative_tolerance=rtol,
              start_values=params, logger=lambda *a: None)
    t = time.perf_counter()
    cs = simulate_fmu(str(fmu), fmi_type="CoSimulation", output=list(COMPARED) + ["C_DE"], **kw)
    t_cs = time.perf_counter() - t
    t = time.perf_counter()
    me = simulate_fmu(str(fmu), fmi_type="ModelExchange", output=list(COMPARED) + ["C_DE", *STATES, *HISTORY_RATES], **kw)
    t_me = time.perf_counter() - t
    return cs, last_per_time(me), t_cs, t_me, step_events(me)


def post_jump_bounds(fmi2_path: Path, interface: str, tab: np.ndarray, me: np.ndarray, idx: list[int], dt: float,
                     params: dict) -> dict[int, dict[str, float]]:
    """At each point k after a discontinuity of the table: sum over x, a, V_B
    of |d y / d u| |u_CS - u_table|, the partials from the FMU at Model
    Exchange's state there."""
    bounds: dict[int, dict[str, float]] = {}
    drv = Driver(fmi2_path, interface)
    try:
        t_first = float(me["time"][0])
        assert drv.init(params=params, inputs={n: interp(tab, t_first, n) for n in ("V_B", "x", "v", "a")}) == OK
        for k in idx:
            tk, tp = float(me["time"][k]), float(me["time"][k - 1])
            x, v, a, V = (interp(tab, tp, n) for n in ("x", "v", "a", "V_B"))
            cs_in = {"x": x + v * dt + 0.5 * a * dt * dt, "a": a, "V_B": V}
            now = {n: interp(tab, tk, n) for n in ("V_B", "x", "v", "a")}
            drv.set_time(tk)
            drv.set_real(now)
            # Model Exchange's histories are measured from where they were at
            # the run's last event, this instance's from its own: the run's
            # physical history is where the rate der(h_i) = -nu_i (c_i
            # sigma_e + h_i) is the run's, at the same x
            states = np.array([me[s][k] for s in STATES] + list(drv.continuous_states()[1][len(STATES):]))
            drv.set_states(states)
            for i, rate in enumerate(HISTORY_RATES, start=1):
                states[i] += (drv.get(rate) - me[rate][k]) / drv.get(f"prony.nu{i}")
            drv.set_states(states)
            gaps = {u: abs(cs_in[u] - now[u]) for u in ("x", "a", "V_B")}
            total = sum(np.abs(drv.dd(COMPARED, [u], [1.0])) * gap for u, gap in gaps.items() if gap > 0.0)
            bounds[k] = dict(zip(COMPARED, np.broadcast_to(total, len(COMPARED)).tolist()))
    finally:
        drv.free()
    return bounds


MATRIX = [(case, events, dt, rtol) for case in CASES for events in (False, True) for dt in (1e-3, 1e-2)
          for rtol in (1e-4, 1e-6, 1e-8, 1e-10)]


R_E = 1e5  # elec.R_E at its default: no case changes it


def agreement(cs: np.ndarray, me: np.ndarray, bounds: dict[int, dict[str, float]], jump: list[int],
              rtol: float) -> tuple[dict[str, float], float]:
    """Asserts each output of ME within 1e-5 of its range (or magnitude) of
    CS's at rtol <= 1e-8, 100 rtol at looser ones (BDF's global error for a
    per-step tolerance), plus 1.5 times the interpolation bound at the points
    that have one; returns the worst difference elsewhere (away from `jump`),
    of the range, and the largest fraction of the allowance used anywhere."""
    limit = 1e-5 if rtol <= 1e-8 else 100 * rtol
    t = cs["time"]
    q_diff = np.abs(me["q"] - cs["q"])
    clean = np.ones(len(t), bool)
    clean[jump] = False
    worst: dict[str, float] = {}
    used = 0.0
    for y in COMPARED:
        # of the output's range or magnitude, whichever is larger (a window's range can be small)
        span = max(float(np.ptp(cs[y])), float(np.max(np.abs(cs[y]))), 1e-300)
        allowed = np.full(len(t), limit * span)
        if y == "i_B":  # the charge's difference carried into the current, with the margin of 1.5
            allowed += 1.5 * q_diff / (me["C_DE"] * R_E)
        for k, b in bounds.items():
            allowed[k] += 1.5 * b[y]
        diff = np.abs(me[y] - cs[y])
        k = int(np.argmax(diff / allowed))
        used = max(used, float(diff[k] / allowed[k]))
        assert diff[k] <= allowed[k], (f"{y} at t = {t[k]:.6g} s: ME {me[y][k]:.12g}, CS {cs[y][k]:.12g}, "
                                       f"difference {diff[k]:.3g}, allowed {allowed[k]:.3g}")
        worst[y] = float(np.max(diff[clean]) / span) if clean.any() else 0.0
    return worst, used


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("case,events,dt,rtol", MATRIX,
                         ids=[f"{c}-{'rows' if e else 'sampled'}-{d * 1e3:g}ms-{r:g}" for c, e, d, r in MATRIX])
def test_stock_fmpy_model_exchange_runs_and_agrees_with_co_simulation(fmu_path, fmi, case, events, dt, rtol):
    motion, volts, params = CASES[case]()
    fmu = fmu_for(f"fmi{fmi}-me", fmu_path)
    breaks = sorted(set(motion.breakpoints()) | set(volts.breakpoints()))
    for t0, t1 in windows(motion, volts, dt):
        tab = table(motion, volts, t0, t1, events)
        cs, me, t_cs, t_me, n_events = run_both(fmu, tab, t0, t1, dt, rtol, params)
        assert cs["time"][-1] == pytest.approx(t1) and me["time"][-1] == pytest.approx(t1), "a run did not complete"
        assert np.allclose(cs["time"], me["time"], rtol=0, atol=1e-9)
        t = cs["time"]
        # the points whose interval holds a discontinuity of the table (at its end included)
        jump = [k for k in range(1, len(t)) if any(t[k - 1] + 1e-9 < b <= t[k] + 1e-9 for b in breaks)]
        jump = sorted(set(jump) | {k + 1 for k in jump if k + 1 < len(t)})
        bounds = post_jump_bounds(fmu_path, f"fmi{fmi}-me", tab, me, jump, dt, params)
        worst, used = agreement(cs, me, bounds, jump, rtol)
        print(f"FMI {fmi} {case} {'rows' if events else 'sampled'} {dt * 1e3:g} ms rtol {rtol:g} "
              f"[{t0:g}, {t1:g}] s: completed; worst away from jumps "
              + ", ".join(f"{y} {w:.1e}" for y, w in worst.items())
              + f"; {used:.0%} of the allowance used at most; {n_events} step or input events; wall time ME {t_me:.2f} s, CS {t_cs:.2f} s ({t_me / t_cs:.2f}x)")


class SineMotion:
    """x = x0 + A sin(2 pi f t) with its v and a: a smooth drive, no
    breakpoints (what table() needs of a MotionProfile)."""

    def __init__(self, x0: float, amplitude: float, hz: float) -> None:
        self.x0, self.amplitude, self.w = x0, amplitude, 2 * math.pi * hz

    def breakpoints(self) -> list[float]:
        return []

    def state(self, t: float) -> tuple[float, float, float]:
        A, w = self.amplitude, self.w
        return self.x0 + A * math.sin(w * t), A * w * math.cos(w * t), -A * w * w * math.sin(w * t)


class SineVoltage:
    """V_B = V0 + A sin(2 pi f t) (what table() needs of a VoltageProfile)."""

    def __init__(self, v0: float, amplitude: float, hz: float) -> None:
        self.v0, self.amplitude, self.w = v0, amplitude, 2 * math.pi * hz

    def breakpoints(self) -> list[float]:
        return []

    def value(self, t: float) -> float:
        return self.v0 + self.amplitude * math.sin(self.w * t)


SMOOTH = {
    "sine-motion": (SineMotion(0.025, 5 * MM, 0.5), VoltageProfile(4000.0)),  # +-5 mm at 0.5 Hz, 4 kV
    "sine-voltage": (SineMotion(0.025, 0.0, 0.5), SineVoltage(3000.0, 3000.0, 1.0)),  # 0-6 kV at 1 Hz
}
SMOOTH_MATRIX = [(case, dt, rtol) for case in SMOOTH for dt in (1e-3, 1e-2) for rtol in (1e-6, 1e-8)]


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("case,dt,rtol", SMOOTH_MATRIX,
                         ids=[f"{c}-{d * 1e3:g}ms-{r:g}" for c, d, r in SMOOTH_MATRIX])
def test_smooth_drives_need_few_restarts_and_agree_with_co_simulation(fmu_path, fmi, case, dt, rtol):
    """Fed at its communication points, a smooth input still changes there
    (fmpy holds V_B and the FMU follows x + v tau + a tau^2 / 2 in between),
    so Co-Simulation, which reports the end of the step it was fed, and Model
    Exchange, which reports the outputs at the inputs set there, differ by the
    interpolation bound at every point.  A step event is asked for only where
    that change matters to fmpy's CVODE (test_input_jumps_behind_the_solver):
    a sinusoidal motion sampled every millisecond needs few (46 of 2,000 at
    rtol 1e-6, none at 1e-8), a sinusoidal voltage (its change of a few volts
    a millisecond moves the charge by far more than the tolerance) needs one
    nearly everywhere."""
    motion, volts = SMOOTH[case]
    fmu = fmu_for(f"fmi{fmi}-me", fmu_path)
    t1 = 2.0
    tab = table(motion, volts, 0.0, t1, False)
    cs, me, t_cs, t_me, n_events = run_both(fmu, tab, 0.0, t1, dt, rtol, {})
    assert cs["time"][-1] == pytest.approx(t1) and me["time"][-1] == pytest.approx(t1), "a run did not complete"
    points = list(range(1, len(cs)))
    bounds = post_jump_bounds(fmu_path, f"fmi{fmi}-me", tab, me, points, dt, {})
    worst, used = agreement(cs, me, bounds, [], rtol)
    if case == "sine-motion" and dt == 1e-3:
        assert n_events <= 0.05 * len(points), n_events
    # every point has an interpolation bound here (the inputs change at each), so the
    # worst difference of the range includes it: i_B = (V_B - q / C_DE) / R_E follows
    # V_B at once, so ME's V_B, set a point ahead of the one CS held, moves it by many
    # times its own small range (the charging current), all of it within the bound
    print(f"FMI {fmi} {case} {dt * 1e3:g} ms rtol {rtol:g}: completed; worst of the range "
          + ", ".join(f"{y} {w:.1e}" for y, w in worst.items())
          + f"; {used:.0%} of the allowance used at most; {n_events} step events in {len(points)} points; wall time ME {t_me:.2f} s, CS {t_cs:.2f} s "
          f"({t_me / t_cs:.2f}x)")
