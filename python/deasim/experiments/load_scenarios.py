"""Experiments with the actuator driving a load (ConstantForceDEA_Load):
what a designer asks of the actuator in use.

- free-stroke: the stroke against a spring when the voltage switches on and
  off, at several voltages (the stroke-voltage curve);
- lift: a weight hanging from the platform, lifted when the voltage is
  switched off: stroke and rise time against the mass;
- blocked-force: the platform clamped between coinciding stops, the force
  on them against the voltage, at three positions;
- position-control: a PI controller on V_B (with the limit and slew rate of
  a real HV amplifier) holds a set position against a stepping load;
- cosim (deasim.tools.cosim): the load as a second FMU, coupled by a master.

Each returns a ScenarioOutput like the position-driven scenarios."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from deasim.runtime.actuator import Actuator, Result
from deasim.runtime.load import ForceProfile, LoadActuator
from deasim.runtime.profiles import VoltageProfile
from deasim.experiments.scenario_base import MM, Scenario, ScenarioOutput

GRAVITY = 9.81


def film_params(act: LoadActuator) -> dict[str, Any]:
    """The film's and frame's parameters of the load actuator, for the position-driven FMU."""
    load_only = ("x_start", "load.", "stop.")
    return {k: v for k, v in act.params.items() if not k.startswith(load_only)}


def quasi_static_force(V: float, x: float, params: dict[str, Any], pos: Actuator) -> float:
    """F_a of the relaxed film at rest at x (the position FMU at initialisation)."""
    from deasim.runtime.profiles import MotionProfile

    with pos.overridden(params):
        r = pos.run(MotionProfile(x).hold(1e-6), VoltageProfile(V), dt=1e-6, outputs=["F_a"])
    return float(r["F_a"][0])


def equilibrium(V: float, force_of_x: Any, params: dict[str, Any], lo: float, hi: float) -> float:
    """Where F_a of the relaxed film (quasi-static curve) equals the load's outward force."""
    with Actuator(tolerance=1e-9) as pos:
        from scipy.optimize import brentq  # lazily: `deasim --help` need not load scipy.optimize
        return brentq(lambda x: quasi_static_force(V, x, params, pos) - force_of_x(x), lo, hi, xtol=1e-10)


def rise_time(t: np.ndarray, x: np.ndarray, t0: float) -> tuple[float, float]:
    """10-90 % rise time of x after t0, and the stroke (final - initial)."""
    sel = t >= t0
    tt, xx = t[sel], x[sel]
    stroke = float(xx[-1] - xx[0])
    if abs(stroke) < 1e-9:
        return float("nan"), stroke
    frac = (xx - xx[0]) / stroke
    t10 = tt[np.argmax(frac >= 0.1)]
    t90 = tt[np.argmax(frac >= 0.9)]
    return float(t90 - t10), stroke


# -- free stroke against a spring --------------------------------------------------


def free_stroke(act: LoadActuator, voltages: Sequence[float] = (1000.0, 2000.0, 3000.0, 4000.0, 5000.0, 6000.0),
                k: float = 100.0, x0: float = 33 * MM, c: float = 1.0, t_on: float = 0.1, t_off: float = 1.6,
                t_end: float = 3.0, dt: float = 1e-3, progress: bool = False) -> ScenarioOutput:
    """The platform against a spring pushing it open (F = k (x0 - x)) and a
    damper; it starts at rest where the relaxed film at 0 V balances the
    spring, the voltage is switched on at t_on and off at t_off.  The
    stroke has a fast part (the film's instantaneous response, within tens
    of ms) and a slow one: at the voltage the frame was designed for the
    thrust is flat, so the film's creep moves the platform on (the rise
    time is dominated by it)."""
    base = {"load.k": k, "load.x0": x0, "load.c": c}
    with act.overridden(base):
        x_rest = equilibrium(0.0, lambda x: k * (x0 - x), film_params(act), 12.5 * MM, x0)
        runs: dict[str, Result] = {}
        summary: dict[str, Any] = {"spring_N_per_m": k, "spring_free_length_mm": x0 / MM, "damper_Ns_per_m": c,
                                   "x_rest_mm": x_rest / MM, "runs": {}}
        with act.overridden({"x_start": x_rest}):
            for V in voltages:
                volts = VoltageProfile(0.0).set(t_on, V).set(t_off, 0.0)
                r = act.run(t_end, voltage=volts, dt=dt)
                r.meta.update({"V": V, "t_on": t_on, "t_off": t_off})
                on = (r["time"] >= t_on) & (r["time"] <= t_off)
                t_rise, _ = rise_time(r["time"][on], r["x"][on], t_on)
                back = r["time"] >= t_off
                runs[f"{V:g}"] = r
                fast = int(np.searchsorted(r["time"], t_on + 0.05))
                summary["runs"][f"{V:g}"] = {
                    "stroke_mm": float(r["x"][on][-1] - x_rest) / MM,
                    "stroke_after_50ms_mm": float(r["x"][fast] - x_rest) / MM,
                    "overshoot_mm": float(np.max(r["x"][on]) - r["x"][on][-1]) / MM,
                    "rise_time_10_90_ms": 1e3 * t_rise,
                    "return_mm": float(r["x"][back][-1] - x_rest) / MM,
                    "min_F_f_N": float(np.min(r["F_f"])),
                    "max_E_field_V_m": float(np.max(np.abs(r["E_field"]))),
                    "warnings": len(r.meta["warnings"]),
                }
    return ScenarioOutput("free-stroke", runs, summary)


# -- lifting a weight ----------------------------------------------------------------


def lift(act: LoadActuator, masses: Sequence[float] = (0.02, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4),
         V_hold: float = 6000.0, c: float = 10.0, t_off: float = 0.1, t_end: float = 5.0, dt: float = 2e-3,
         progress: bool = False) -> ScenarioOutput:
    """A weight hangs from the platform: gravity pulls it open (g = 9.81 m/s2
    towards larger x, the contract's g = -9.81).  Under V_hold the film gives
    way and the platform rests on the outer stop; at t_off the voltage is
    switched off and the film lifts the weight until the force of the
    stiffening film balances it (or the inner stop is reached); a damper c
    in the guide settles the weight."""
    runs: dict[str, Result] = {}
    x_top = act.parameter_value("stop.x_max")
    summary: dict[str, Any] = {"V_hold_V": V_hold, "gravity_m_s2": GRAVITY, "damper_Ns_per_m": c,
                               "start_mm": x_top / MM, "runs": {}}
    for m in masses:
        with act.overridden({"load.m": m, "load.c": c, "g": -GRAVITY, "x_start": x_top}):
            r = act.run(t_end, voltage=VoltageProfile(V_hold).set(t_off, 0.0), dt=dt)
        t_rise, stroke = rise_time(r["time"], r["x"], t_off)
        fast = int(np.searchsorted(r["time"], t_off + 0.1))
        runs[f"{m:g}"] = r
        summary["runs"][f"{m:g}"] = {
            "weight_N": m * GRAVITY,
            "lift_mm": -stroke / MM,
            "lift_after_100ms_mm": float(x_top - r["x"][fast]) / MM,
            "rise_time_10_90_ms": 1e3 * t_rise if stroke < -1e-9 else None,
            "end_mm": float(r["x"][-1]) / MM,
            "at_inner_stop": bool(r["x"][-1] <= act.parameter_value("stop.x_min")),
        }
    return ScenarioOutput("lift", runs, summary)


# -- blocked force ------------------------------------------------------------------------


def blocked_force(act: LoadActuator, positions: Sequence[float] = (19 * MM, 25 * MM, 33 * MM),
                  voltages: Sequence[float] = (0.0, 1000.0, 2000.0, 3000.0, 4000.0, 5000.0, 6000.0),
                  hold: float = 1.0, dt: float = 2e-3, progress: bool = False) -> ScenarioOutput:
    """The platform clamped between coinciding stops at each position; the
    voltage steps up every `hold` seconds.  The blocked force is the stops'
    force at the end of each hold, relative to 0 V."""
    runs: dict[str, Result] = {}
    summary: dict[str, Any] = {"hold_s": hold, "positions": {}}
    for x in positions:
        volts = VoltageProfile(voltages[0])
        for i, V in enumerate(voltages[1:], start=1):
            volts.set(i * hold, V)
        with act.overridden({"stop.x_min": x, "stop.x_max": x, "x_start": x}):
            r = act.run(hold * len(voltages), voltage=volts, dt=dt)
        ends = [int(np.searchsorted(r["time"], (i + 1) * hold - 1e-9)) for i in range(len(voltages))]
        F = [float(r["F_stop"][j]) for j in ends]
        runs[f"{x / MM:g}"] = r
        summary["positions"][f"{x / MM:g}"] = {
            "F_stop_N": F,
            "blocked_force_N": [f - F[0] for f in F],
            "voltages_V": list(voltages),
        }
    return ScenarioOutput("blocked-force", runs, summary)


# -- position control -----------------------------------------------------------------------


def position_control(act: LoadActuator, x_set: float = 25 * MM, F0: float = 1.5, c: float = 3.0,
                     steps: Sequence[tuple[float, float]] = ((1.0, 0.3), (2.0, -0.3), (3.0, 0.0)),
                     setpoints: Sequence[tuple[float, float]] = ((4.0, 28 * MM), (5.0, 25 * MM)),
                     Kp: float = 5e5, Ki: float = 5e6, V_max: float = 6000.0, slew: float = 20000.0,
                     t_end: float = 6.0, dt: float = 1e-3, progress: bool = False) -> ScenarioOutput:
    """A PI controller on V_B holds the platform at x_set against a constant
    outward load F0 (and a damper c) and steps of F_ext; then the set point
    moves out and back.  Opening is driven by the voltage; closing is
    limited by how fast the stretched film recovers its force (its
    viscoelastic hysteresis), whatever the controller does.  V_B is
    limited to [0, V_max] and its slew rate to `slew` V/s, as by an HV
    amplifier; the integrator stops while the output is limited (no
    wind-up).  The controller runs here, in Python, one FMU step per
    control period dt."""
    with act.overridden({"load.F0": F0, "load.c": c, "x_start": x_set}):
        film = film_params(act)
        with Actuator(tolerance=1e-9) as pos:
            from scipy.optimize import brentq  # lazily: `deasim --help` need not load scipy.optimize
            V0 = brentq(lambda V: quasi_static_force(V, x_set, film, pos) - F0, 0.0, V_max, xtol=1e-6)
        load = ForceProfile(0.0)
        for t, F in steps:
            load.set(t, F)
        target = VoltageProfile(x_set)
        for t, x in setpoints:
            target.set(t, x)
        loop = act.start(0.0, V_B=V0, F_ext=0.0)
        n = int(round(t_end / dt))
        rows = np.empty((n + 1, 7))
        integral, V = V0 / Ki, V0  # the integrator holds the voltage of the equilibrium
        x_i, F_a_i = loop.output_names.index("x"), loop.output_names.index("F_a")
        out = loop.outputs()
        rows[0] = (0.0, x_set, out[x_i], V, 0.0, 0.0, out[F_a_i])
        for k in range(n):
            t = k * dt
            err = target.value(t) - out[x_i]
            wanted = Kp * err + Ki * (integral + err * dt)
            V_new = float(np.clip(wanted, max(0.0, V - slew * dt), min(V_max, V + slew * dt)))
            if V_new == wanted:  # not limited: integrate (conditional integration)
                integral += err * dt
            V = V_new
            F = load.value(t)
            out = loop.step(dt, V, F)
            rows[k + 1] = (t + dt, target.value(t), out[x_i], V, F, err, out[F_a_i])
    names = ["time", "x_set", "x", "V_B", "F_ext", "error", "F_a"]
    data = np.rec.fromarrays(rows.T, names=names)
    units = {"time": "s", "x_set": "m", "x": "m", "V_B": "V", "F_ext": "N", "error": "m", "F_a": "N"}
    r = Result(np.asarray(data), units, {"V0": V0})
    settle = {}
    for t0, _ in list(steps) + list(setpoints):
        sel = (r["time"] > t0) & (r["time"] <= t0 + 1.0)
        e = np.abs(r["x"][sel] - r["x_set"][sel])
        settle[f"{t0:g}"] = {"peak_error_mm": float(np.max(e)) / MM,
                             "error_after_0.5s_um": float(e[np.searchsorted(r["time"][sel], t0 + 0.5)]) / 1e-6}
    summary = {"x_set_mm": x_set / MM, "F0_N": F0, "V_equilibrium_V": V0, "Kp_V_per_m": Kp, "Ki_V_per_m_s": Ki,
               "V_max_V": V_max, "slew_V_per_s": slew, "events": settle,
               "rms_error_um": float(np.sqrt(np.mean((r["x"] - r["x_set"]) ** 2))) / 1e-6,
               "voltage_range_V": [float(np.min(r["V_B"])), float(np.max(r["V_B"]))]}
    return ScenarioOutput("position-control", {"control": r}, summary)


def _cosim(act: LoadActuator | None = None, **kwargs: Any) -> ScenarioOutput:
    from deasim.tools.cosim import cosim

    return cosim(act, **kwargs)


LOAD_SCENARIOS: dict[str, Scenario] = {s.name: s for s in (
    Scenario("free-stroke", "stroke against a spring, voltage on and off, at 1-6 kV (the stroke-voltage curve)",
             free_stroke, "free_stroke_figures", "load", "deasim.experiments.load_figures"),
    Scenario("lift", "a weight lifted when the voltage is switched off: stroke and rise time against the mass",
             lift, "lift_figures", "load", "deasim.experiments.load_figures"),
    Scenario("blocked-force", "the platform clamped at three positions: force on the stops against voltage",
             blocked_force, "blocked_force_figures", "load", "deasim.experiments.load_figures"),
    Scenario("position-control", "a PI controller on V_B (limited, slew-rate limited) holds a set position",
             position_control, "position_control_figures", "load", "deasim.experiments.load_figures"),
    Scenario("cosim", "the load as a second FMU (LoadSpringDamper) in an fmpy and a libcosim master: coupling error",
             _cosim, "cosim_figures", "load", "deasim.experiments.load_figures"),
)}
