"""The seed's experiments as named scenarios.

A Scenario knows its run (a function of an Actuator and keyword arguments
that returns a ScenarioOutput: the runs and the summary numbers), and its
figures.  A scenario leaves the Actuator's parameters as they were: where the
experiment itself fixes one (the film specimen alone: the frame disabled), it
changes it for its own runs only (Actuator.overridden).

How the seed's tests start, as the scenarios define them:
- the film is "relaxed at start" (film.relaxed_at_start, the FMU's default):
  it has rested at the first position for ever, so its stress there is the
  relaxed c0 sigma_e.  The seed's specimen is preconditioned and then rests
  before each test; its prestretch history (lambda_p = 3 in y, applied when
  the film was glued) is part of the pure-shear state of eq. (1), not a
  separate event;
- t_rest is the time at rest at the first position, at 0 V, before a work
  cycle's voltage step (default 0: the step at t = 0, as in Fig. 16);
- the cyclic test of Fig. 13 starts from the virgin length x' = 5 mm, as
  the seed's does, and is driven to 36 mm at 1 mm/s before cycling.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any, Callable

import numpy as np

from deasim.runtime.actuator import Actuator, Result
from deasim.runtime.profiles import MotionProfile, VoltageProfile
from deasim.experiments.scenario_base import MM, Scenario, ScenarioOutput

__all__ = ["MM", "SCENARIOS", "Scenario", "ScenarioOutput"]

# -- profiles of the seed's tests --------------------------------------------


def ramp_hold_motion(speed: float, x_start: float = 14 * MM, x_peak: float = 36 * MM,
                     x_back: float = 29 * MM, hold: float = 30.0, back_speed: float = 1 * MM) -> MotionProfile:
    """Ramp-hold validation test (seed Fig. 14): up at `speed`, hold, back at 1 mm/s, hold."""
    return MotionProfile(x_start).ramp(x_peak, speed).hold(hold).ramp(x_back, back_speed).hold(hold)


def work_cycle_profiles(v_max: float = 0.8 * MM, voltage: float = 6000.0, x_min: float = 14 * MM,
                        x_max: float = 36 * MM, accel_time: float = 0.5,
                        t_rest: float = 0.0) -> tuple[MotionProfile, VoltageProfile, float]:
    """Work cycle (seed Fig. 16): after `t_rest` at rest and 0 V, the voltage
    is stepped on and the opening starts with a trapezoidal velocity of peak
    v_max (accelerating over accel_time); at the longest length the voltage is
    removed and the platform closes.  Returns the profiles and the time the
    opening ends."""
    accel = v_max / accel_time
    motion = MotionProfile(x_min).hold(t_rest).move(x_max, v_max, accel)
    t_open = motion.end_time
    motion.move(x_min, v_max, accel)
    volts = VoltageProfile(0.0).set(t_rest, voltage).set(t_open, 0.0)
    return motion, volts, t_open


# -- analysis helpers ----------------------------------------------------------


def phase(res: Result, t_from: float, t_to: float) -> np.ndarray:
    t = res["time"]
    return (t > t_from) & (t <= t_to + 1e-12)


def band_over(x: np.ndarray, f: np.ndarray, x_lo: float, x_hi: float) -> tuple[float, float, float]:
    """(mean, min, max) of f where x_lo <= x <= x_hi."""
    sel = (x >= x_lo - 1e-12) & (x <= x_hi + 1e-12)
    if not np.any(sel):
        raise ValueError(f"no samples between x = {x_lo} and {x_hi} m")
    return float(np.mean(f[sel])), float(np.min(f[sel])), float(np.max(f[sel]))


def widest_range_within(x: np.ndarray, f: np.ndarray, band: float) -> tuple[float, float]:
    """Widest x-interval (x monotonic) over which max(f) - min(f) <= band."""
    order = np.argsort(x)
    xs, fs = x[order], f[order]
    best = (float(xs[0]), float(xs[0]))
    j = 0
    hi: deque[int] = deque()
    lo: deque[int] = deque()
    for i in range(len(xs)):
        while hi and fs[hi[-1]] <= fs[i]:
            hi.pop()
        hi.append(i)
        while lo and fs[lo[-1]] >= fs[i]:
            lo.pop()
        lo.append(i)
        while fs[hi[0]] - fs[lo[0]] > band:
            j += 1
            if hi[0] < j:
                hi.popleft()
            if lo[0] < j:
                lo.popleft()
        if xs[i] - xs[j] > best[1] - best[0]:
            best = (float(xs[j]), float(xs[i]))
    return best


def delta_force(x_open: np.ndarray, f_open: np.ndarray, x_close: np.ndarray, f_close: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """Delta F_f(x) = closing (OFF) force minus opening (ON) force at the same x."""
    o, c = np.argsort(x_open), np.argsort(x_close)

    def at(x: np.ndarray) -> np.ndarray:
        return np.interp(x, x_close[c], f_close[c]) - np.interp(x, x_open[o], f_open[o])

    return at


def fit_exponential_time_constant(t: np.ndarray, y: np.ndarray) -> float:
    """Time constant of y(t) ~ y_inf + A exp(-t/tau), from the 1/e crossing of
    the normalised transient (robust and model-free)."""
    y_inf, y0 = y[-1], y[0]
    if y0 == y_inf:
        return float("nan")
    r = (y - y_inf) / (y0 - y_inf)
    k = int(np.argmax(r <= math.exp(-1.0)))
    if k == 0:
        return float("nan")
    # linear interpolation of the crossing
    t1, t2, r1, r2 = t[k - 1], t[k], r[k - 1], r[k]
    return float(t1 + (math.exp(-1.0) - r1) * (t2 - t1) / (r2 - r1) - t[0])


# -- the scenarios ---------------------------------------------------------------

FILM_ALONE = {"frame.enabled": False}  # the seed's material tests: the specimen without the frame


def ramp_hold(act: Actuator, speeds_mm_s: tuple[float, ...] = (0.1, 0.5, 1.0, 5.0, 10.0),
              voltage: float = 4000.0, dt: float = 0.05, progress: bool = False) -> ScenarioOutput:
    """Film specimen alone (frame disabled): the ramp-hold test of Figs. 14-15
    at each speed, at 0 V and at `voltage` (applied before the motion starts,
    4 kV as in the seed): the Maxwell force is the difference of the two."""
    runs: dict[str, Result] = {}
    summary: dict[str, Any] = {"voltage_V": voltage, "speeds_mm_s": list(speeds_mm_s), "runs": {}}
    with act.overridden(FILM_ALONE):
        for s in speeds_mm_s:
            motion = ramp_hold_motion(s * MM)
            step = min(dt, 0.05 * MM / (s * MM))  # at least one sample per 0.05 mm of ramp
            r0 = act.run(motion, VoltageProfile(0.0), dt=step, progress=progress)
            r1 = act.run(motion, VoltageProfile(voltage), dt=step, progress=progress)
            runs[f"{s:g}mm/s_0V"], runs[f"{s:g}mm/s_{voltage:g}V"] = r0, r1
            i_peak = int(np.argmax(r0["F_ve"]))
            t_ramp_end = (36 - 14) / s
            i_hold_end = int(np.searchsorted(r0["time"], t_ramp_end + 30.0 - 1e-9))
            maxwell = r1["F_f"] - r0["F_f"]
            summary["runs"][f"{s:g}"] = {
                "peak_F_ve_0V_N": float(r0["F_ve"][i_peak]),
                "F_ve_end_of_hold_0V_N": float(r0["F_ve"][i_hold_end]),
                "relaxation_in_hold_percent": float(100 * (1 - r0["F_ve"][i_hold_end] / r0["F_ve"][i_peak])),
                "final_F_ve_0V_N": float(r0["F_ve"][-1]),
                "maxwell_at_36mm_N": float(maxwell[i_hold_end]),
                "maxwell_vs_eq7_max_abs_N": float(np.max(np.abs(maxwell - r1["F_em"]))),
                "min_F_f_N": float(min(np.min(r0["F_f"]), np.min(r1["F_f"]))),
            }
    return ScenarioOutput("ramp-hold", runs, summary)


def work_cycle(act: Actuator, speeds_mm_s: tuple[float, ...] = (0.4, 0.8, 2.0, 5.0, 10.0),
               voltage: float = 6000.0, x_range_mm: tuple[float, float] = (19.0, 33.0), dt: float = 0.01,
               progress: bool = False) -> ScenarioOutput:
    """Film specimen alone: opening under voltage, closing at 0 V, at several
    peak speeds (Figs. 16-17); Delta F_f (closing OFF minus opening ON force
    at the same x) against speed, and whether the film keeps its tension."""
    runs: dict[str, Result] = {}
    summary: dict[str, Any] = {"voltage_V": voltage, "x_range_mm": list(x_range_mm), "runs": {}}
    lo, hi = x_range_mm[0] * MM, x_range_mm[1] * MM
    with act.overridden(FILM_ALONE):
        for s in speeds_mm_s:
            motion, volts, t_open = work_cycle_profiles(s * MM, voltage)
            step = min(dt, 0.05 * MM / (s * MM))  # at least one sample per 0.05 mm
            res = act.run(motion, volts, dt=step, progress=progress)
            res.meta["t_open"] = t_open
            runs[f"{s:g}mm/s"] = res
            op, cl = phase(res, 0.0, t_open), phase(res, t_open, res["time"][-1])
            dF = delta_force(res["x"][op], res["F_f"][op], res["x"][cl], res["F_f"][cl])
            xs = np.linspace(lo, hi, 57)
            d = dF(xs)
            closing_in_range = cl & (res["x"] >= lo - 1e-12) & (res["x"] <= hi + 1e-12)
            summary["runs"][f"{s:g}"] = {
                "delta_F_f_mean_N": float(np.mean(d)),
                "delta_F_f_at_25mm_N": float(dF(np.array([25 * MM]))[0]),
                "delta_F_f_min_N": float(np.min(d)),
                "F_f_on_mean_N": band_over(res["x"][op], res["F_f"][op], lo, hi)[0],
                "F_f_off_mean_N": band_over(res["x"][cl], res["F_f"][cl], lo, hi)[0],
                "min_F_f_opening_N": float(np.min(res["F_f"][op | (res["time"] == 0.0)])),
                "min_F_f_closing_in_range_N": float(np.min(res["F_f"][closing_in_range])),
                "max_E_field_V_m": float(np.max(np.abs(res["E_field"]))),
                "warnings": len(res.meta.get("warnings", [])),
            }
    return ScenarioOutput("work-cycle", runs, summary)


def thrust(act: Actuator, v_max_mm_s: float = 0.8, voltage: float = 6000.0,
           x_range_mm: tuple[float, float] = (19.0, 33.0), band_N: float | None = None, dt: float = 0.01,
           progress: bool = False) -> ScenarioOutput:
    """F_f and the available thrust F_a against x with the frame (Fig. 18): the
    thrust's mean and band over the range in each state, as values and as a
    percentage of F_ref (the mean ON-state film force over the range, the
    film alone: the force the frame balances), and the widest range over
    which the ON-state thrust stays within `band_N` (default: the band over
    x_range)."""
    motion, volts, t_open = work_cycle_profiles(v_max_mm_s * MM, voltage)
    res = act.run(motion, volts, dt=dt, progress=progress)
    res.meta["t_open"] = t_open
    with act.overridden(FILM_ALONE):
        film = act.run(motion, volts, dt=dt, progress=progress)
    film.meta["t_open"] = t_open
    lo, hi = x_range_mm[0] * MM, x_range_mm[1] * MM
    op, cl = phase(res, 0.0, t_open), phase(res, t_open, res["time"][-1])
    on_mean, on_min, on_max = band_over(res["x"][op], res["F_a"][op], lo, hi)
    off_mean, off_min, off_max = band_over(res["x"][cl], res["F_a"][cl], lo, hi)
    f_ref = band_over(film["x"][op], film["F_f"][op], lo, hi)[0]
    band = band_N if band_N is not None else on_max - on_min
    w_lo, w_hi = widest_range_within(res["x"][op], res["F_a"][op], band)
    summary = {
        "voltage_V": voltage,
        "v_max_mm_s": v_max_mm_s,
        "x_range_mm": list(x_range_mm),
        "on_thrust_mean_N": on_mean,
        "on_thrust_min_N": on_min,
        "on_thrust_max_N": on_max,
        "on_thrust_band_N": on_max - on_min,
        "F_ref_N": f_ref,
        "on_thrust_mean_percent_of_F_ref": 100 * on_mean / f_ref,
        "on_thrust_band_percent_of_F_ref": 100 * (on_max - on_min) / f_ref,
        "off_thrust_mean_N": off_mean,
        "off_thrust_band_N": off_max - off_min,
        "band_N": band,
        "range_within_band_mm": [1e3 * w_lo, 1e3 * w_hi],
        "warnings": len(res.meta.get("warnings", [])),
    }
    return ScenarioOutput("thrust", {"thrust": res, "film-alone": film}, summary)


def cyclic_profiles(speed: float = 1 * MM, x_virgin: float = 5 * MM, x_low: float = 14 * MM, x_high: float = 36 * MM,
                    levels: tuple[tuple[float, int], ...] = ((0.0, 8), (3000.0, 3), (6000.0, 3))
                    ) -> tuple[MotionProfile, VoltageProfile, list[tuple[float, float, float]]]:
    """The seed's cyclic test (Fig. 13): from the virgin length x' = 5 mm up
    to 36 mm, then cycles 36 -> 14 -> 36 mm at 1 mm/s; eight at 0 V, three at
    3 kV, three at 6 kV (each voltage from the start of its first cycle).
    Returns the profiles and, per cycle, (start, end, voltage)."""
    motion = MotionProfile(x_virgin).ramp(x_high, speed)
    volts = VoltageProfile(0.0)
    cycles = []
    for V, n in levels:
        if V != volts.value(motion.end_time):
            volts.set(motion.end_time, V)
        for _ in range(n):
            t0 = motion.end_time
            motion.ramp(x_low, speed).ramp(x_high, speed)
            cycles.append((t0, motion.end_time, V))
    return motion, volts, cycles


def cyclic(act: Actuator, speed_mm_s: float = 1.0, dt: float = 0.05, progress: bool = False) -> ScenarioOutput:
    """Film specimen alone: the cyclic test of Fig. 13 at 0, 3 and 6 kV.  For
    each voltage, the last cycle's hysteresis: the area of its force-length
    loop (the energy the film dissipates per cycle) and the mean gap between
    the loading and the unloading force over 19-33 mm."""
    motion, volts, cycles = cyclic_profiles(speed_mm_s * MM)
    with act.overridden(FILM_ALONE):
        res = act.run(motion, volts, dt=dt, progress=progress)
    res.meta["cycles"] = cycles
    per_voltage: dict[str, Any] = {}
    for V in sorted({c[2] for c in cycles}):
        t0, t1, _ = [c for c in cycles if c[2] == V][-1]
        sel = (res["time"] >= t0 - 1e-9) & (res["time"] <= t1 + 1e-9)
        x, F = res["x"][sel], res["F_f"][sel]
        # unloading (x falls to 14 mm), then loading: the path integral of F dx
        # is the loop's area, the work the film dissipates in the cycle
        area = float(np.trapezoid(F, x))
        k_low = int(np.argmin(x))
        unloading_minus_loading = delta_force(x[k_low:], F[k_low:], x[:k_low + 1], F[:k_low + 1])
        gap = float(np.mean(-unloading_minus_loading(np.linspace(19 * MM, 33 * MM, 57))))
        per_voltage[f"{V:g}"] = {"loop_area_mJ": 1e3 * area, "loading_minus_unloading_mean_N": gap,
                                 "min_F_f_N": float(np.min(F))}
    areas = [v["loop_area_mJ"] for v in per_voltage.values()]
    summary = {
        "speed_mm_s": speed_mm_s,
        "cycles": len(cycles),
        "min_F_f_N": float(np.min(res["F_f"][res["time"] > 0])),
        "last_cycle": per_voltage,
        "loop_area_spread_percent": 100 * (max(areas) - min(areas)) / float(np.mean(areas)),
        "warnings": len(res.meta.get("warnings", [])),
    }
    return ScenarioOutput("cyclic", {"cyclic": res}, summary)


def step_response(act: Actuator, voltage: float = 4000.0, x_hold_mm: float = 25.0,
                  x_step_mm: tuple[float, float] = (20.0, 30.0), progress: bool = False) -> ScenarioOutput:
    """Fast changes of voltage and of position (the seed's abstract): a voltage
    step on and off at fixed x, and a position jump with the voltage on.  The
    time constants of the transients are measured from the runs and printed
    beside the model's own (R_E C_DE and 1/nu_i)."""
    del progress  # short runs
    runs: dict[str, Result] = {}
    # voltage step: 0 -> V at t = 1 ms, V -> 0 at t = 6 ms, fine grid
    motion = MotionProfile(x_hold_mm * MM).hold(0.011)
    volts = VoltageProfile(0.0).set(0.001, voltage).set(0.006, 0.0)
    rv = act.run(motion, volts, dt=2e-6)
    runs["voltage-step"] = rv
    on = phase(rv, 0.001 - 1e-12, 0.006)
    t_on = rv["time"][on]
    tau_q = fit_exponential_time_constant(t_on, rv["q"][on])
    i_peak = float(np.max(rv["i_B"]))
    R_E = float(act.parameter_value("elec.R_E"))
    R_L = float(act.parameter_value("elec.R_L"))
    C = float(rv["C_DE"][0])
    tau_model = C * R_E * R_L / (R_E + R_L)
    # position jump with the voltage on: x_step[0] -> x_step[1] at t = 1 s, on a
    # grid that resolves both the current spike (tau_RC) and the relaxation
    t_jump, t_hold = 1.0, 60.0
    motion2 = MotionProfile(x_step_mm[0] * MM).hold(t_jump).step(x_step_mm[1] * MM).hold(t_hold)
    grid = np.unique(np.concatenate([np.linspace(0.0, t_jump, 11),
                                     t_jump + np.geomspace(1e-7, t_hold, 600)]))
    rp = act.run(motion2, VoltageProfile(voltage), grid=grid)
    runs["position-step"] = rp
    after = rp["time"] > t_jump
    t_a, f_a = rp["time"][after] - t_jump, rp["F_ve"][after]
    taus = fit_two_exponentials(t_a, f_a, (1 / float(act.parameter_value("prony.nu1")),
                                            1 / float(act.parameter_value("prony.nu2"))))
    i_jump = float(np.max(np.abs(rp["i_B"][after])))
    C2 = float(rp["C_DE"][after][0])
    q0 = float(rp["q"][~after][-1])
    nu1, nu2 = float(act.parameter_value("prony.nu1")), float(act.parameter_value("prony.nu2"))
    summary = {
        "voltage_V": voltage,
        "charge_time_constant_measured_s": tau_q,
        "charge_time_constant_model_s": tau_model,
        "current_peak_A": i_peak,
        "current_peak_model_A": voltage / R_E,
        "position_step_mm": list(x_step_mm),
        "force_step_N": float(f_a[0] - rp["F_ve"][~after][-1]),
        "force_relaxation_time_constants_fitted_s": list(taus),
        "prony_time_constants_s": [1 / nu1, 1 / nu2],
        "current_spike_after_jump_A": i_jump,
        "current_spike_after_jump_model_A": (voltage - q0 / C2) / R_E,
    }
    return ScenarioOutput("step-response", runs, summary)


def fit_two_exponentials(t: np.ndarray, y: np.ndarray, guess: tuple[float, float]) -> tuple[float, float]:
    """Time constants of y ~ a0 + a1 exp(-t/tau1) + a2 exp(-t/tau2), least squares."""
    from scipy.optimize import curve_fit

    def model(tt: np.ndarray, a0: float, a1: float, l1: float, a2: float, l2: float) -> np.ndarray:
        return a0 + a1 * np.exp(-tt * np.exp(-l1)) + a2 * np.exp(-tt * np.exp(-l2))

    span = float(y[0] - y[-1])
    p0 = [float(y[-1]), 0.5 * span, math.log(guess[0]), 0.5 * span, math.log(guess[1])]
    popt, _ = curve_fit(model, t, y, p0=p0, maxfev=20000)
    return tuple(sorted((float(math.exp(popt[2])), float(math.exp(popt[4])))))  # type: ignore[return-value]


SCENARIOS: dict[str, Scenario] = {s.name: s for s in (
    Scenario("ramp-hold", "ramp-hold tests at five rates, 0 and 4 kV (seed Figs. 14-15)", ramp_hold, "ramp_hold_figures"),
    Scenario("work-cycle", "work cycles at five peak speeds, 6 kV opening (seed Figs. 16-17)", work_cycle,
             "work_cycle_figures"),
    Scenario("thrust", "film force and available thrust with the frame (seed Fig. 18)", thrust, "thrust_figures"),
    Scenario("cyclic", "cyclic test 14 <-> 36 mm at 0, 3 and 6 kV (seed Fig. 13)", cyclic, "cyclic_figures"),
    Scenario("step-response", "voltage step and position jump: time constants", step_response,
             "step_response_figures"),
)}
