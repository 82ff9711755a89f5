"""Model Exchange's global error over whole runs in stock fmpy, against a
tight Co-Simulation run (rtol 1e-11, whose CVODE works at 1e-12) read as
Model Exchange reports: at each row, after that row's inputs are set.

fmpy 0.3.32's simulate_fmu(fmi_type="ModelExchange") with its defaults, fed
a table sampled every millisecond, whole runs (no windows): the existing
matrix's cases (work cycles, ramp-hold tests, random acceleration) and
steady ramps from 0.1 to 20 mm/s over 8 to 60 s, at rtol 1e-4 to 1e-10.

What is checked, and why those outputs: the charge q, the film forces F_f
and F_ve and the energy accounts E_B, E_RL and W_em have no direct feedthrough
from an input that jumps in these tables, so at every point they are the
states' own accuracy; they must lie within 10 rtol of their range, or 1e-7
where that is larger, of the tight run.  Before issue 28 they did not:
- q and E_B, 36 rtol of their range on a 5 mm/s ramp at rtol 1e-6, 46 on
  the 10 mm/s one: fmpy's CVODE kept one Jacobian while the charge's rate
  of decay, 1/(R C_DE(x)), fell 6.6 times along the stroke; now the FMU asks
  for a step event when it has moved 15 %.
- F_f and F_ve, 12 to 86 rtol of their range at 1e-6 and 1e-8: the Prony
  histories, of the size of c_i sigma_e, several times the force's range,
  were weighed by fmpy at rtol times that size.  Now Model Exchange's
  history states are their changes since the last event (model_me_offsets),
  with a nominal of 3 % of the modulus scale.
- W_em, up to 54 rtol of its range: its nominal, the electrostatic energy at
  breakdown in the film, was 3.5 times its range over the work cycle; it is
  now a tenth of that.

Printed, not held to that bar (issue 28 is open on it):
- E_RE, the loss in the electrodes, whose rate R_E i_B^2 is the square
  of a small difference, i_B = (V_B - q / C_DE) / R_E: on a ramp the
  charge's relative error is magnified by x / (2 tau_RC v), 25,000 at
  5 mm/s, so no error control on q resolves it.
docs/model-exchange-accuracy.md gives the whole table, both interfaces.
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.simulation import apply_start_values, instantiate_fmu

from deasim.runtime.profiles import MotionProfile, VoltageProfile
from test_model_exchange_in_fmpy import CASES, last_per_time, step_events, table

MM = 1e-3
HELD = ("q", "F_f", "F_ve", "E_B", "E_RL", "W_em")
REPORTED = ("E_RE",)
RTOLS = (1e-4, 1e-6, 1e-8, 1e-10)


def steady_ramp(speed_mm_s: float, duration: float) -> tuple[MotionProfile, VoltageProfile, dict]:
    """From 14 mm at a constant speed for `duration` (then held if it reaches 36 mm), 4 kV, no frame."""
    x1 = min(36 * MM, 14 * MM + speed_mm_s * MM * duration)
    ramp_time = (x1 - 14 * MM) / (speed_mm_s * MM)
    motion = MotionProfile(14 * MM).ramp(x1, speed_mm_s * MM).hold(max(0.0, duration - ramp_time))
    return motion, VoltageProfile(4000.0), {"frame.enabled": False}


def right_limits(fmu: str, tab: np.ndarray, rtol: float, params: dict, outputs: tuple[str, ...]) -> np.ndarray:
    """Co-Simulation in stock fmpy's own FMU classes, reporting what Model
    Exchange reports: at each row the outputs read after that row's inputs
    are set (the right limit), then a step to the next row.  fmpy's
    simulate_fmu reads them after the step, before the next row's inputs (the
    left limit), which at a jump of V_B, v or a between rows differs from the
    right limit by the jump's whole effect: compared with that, ME's F_f on a
    ramp-hold test was 1e5 rtol of its range "off" at the ramp's corners."""
    md = read_model_description(fmu)
    unzipped = extract(fmu)
    try:
        slave = instantiate_fmu(unzipped, md, fmi_type="CoSimulation")
        refs = {v.name: v.valueReference for v in md.modelVariables}
        rows = last_per_time(tab)  # the right value at a repeated time
        inputs = [n for n in rows.dtype.names if n != "time"]
        vr_in, vr_out = [refs[n] for n in inputs], [refs[n] for n in outputs]
        t = rows["time"]
        slave.setupExperiment(tolerance=rtol, startTime=float(t[0]), stopTime=float(t[-1]))
        apply_start_values(slave, md, params)
        slave.enterInitializationMode()
        slave.setReal(vr_in, [float(rows[n][0]) for n in inputs])
        slave.exitInitializationMode()
        out = np.zeros(len(rows), dtype=[("time", float)] + [(n, float) for n in outputs])
        out["time"] = t
        for k in range(len(rows)):
            slave.setReal(vr_in, [float(rows[n][k]) for n in inputs])
            out[k] = (t[k], *slave.getReal(vr_out))
            if k + 1 < len(rows):
                slave.doStep(float(t[k]), float(t[k + 1] - t[k]))
        slave.terminate()
        slave.freeInstance()
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    return out


def errors_of_range(ref: np.ndarray, res: np.ndarray, names: tuple[str, ...]) -> dict[str, float]:
    """Each output's largest difference from the reference, of the reference's
    range, at the reference's times (a run's extra last point at its stop
    time, off the table's grid, is left out)."""
    at = np.searchsorted(res["time"], ref["time"] - 1e-9)
    assert np.all(at < len(res)) and np.allclose(res["time"][at], ref["time"], rtol=0, atol=1e-9)
    res = res[at]
    return {y: float(np.max(np.abs(res[y] - ref[y]))) / max(float(np.ptp(ref[y])), 1e-300) for y in names}


ALL = dict(CASES)
for _speed, _duration in ((0.1, 60.0), (1.0, 30.0), (5.0, 8.0), (20.0, 8.0)):
    ALL[f"steady-{_speed:g}mm/s-{_duration:g}s"] = (lambda s=_speed, d=_duration: steady_ramp(s, d))


# Every case holds.  Until the histories were measured from the last event,
# q and E_B on the steady 5 and 20 mm/s ramps missed at rtol 1e-8 (2.0 and
# 1.04 times the bar) for 1 to 3 ms after the ramp's end, where fmpy's CVODE
# restarts at order 1; they are now at 7.4 and 6.5 rtol of their range.
@pytest.mark.parametrize("case", list(ALL))
def test_model_exchange_within_10_rtol_of_a_tight_run_over_whole_runs(fmu_path, case):
    motion, volts, params = ALL[case]()
    end = max(motion.end_time, max(volts.breakpoints(), default=0.0))
    tab = table(motion, volts, 0.0, end, False)
    kw = dict(start_time=0.0, stop_time=end, output_interval=1e-3, input=tab, start_values=params,
              logger=lambda *a: None, output=list(HELD + REPORTED))
    ref = right_limits(str(fmu_path), tab, 1e-11, params, HELD + REPORTED)
    lines, failures = [], []
    for rtol in RTOLS:
        raw = simulate_fmu(str(fmu_path), fmi_type="ModelExchange", relative_tolerance=rtol, **kw)
        me = last_per_time(raw)
        assert me["time"][-1] == pytest.approx(end)
        bar = max(10 * rtol, 1e-7)
        errors = errors_of_range(ref, me, HELD + REPORTED)
        per_tol = {y: err / max(rtol, 1e-8) for y, err in errors.items()}
        failures += [f"rtol {rtol:g}: {y} {errors[y]:.3g} of its range, allowed {bar:.3g}"
                     for y in HELD if not errors[y] <= bar]
        lines.append(f"  rtol {rtol:g}: error / (range x max(rtol, 1e-8)) "
                     + ", ".join(f"{y} {v:.2g}" for y, v in per_tol.items()) + f"; {step_events(raw)} events")
    print(f"{case}, stock fmpy Model Exchange against CS at 1e-11, whole run of {end:g} s at 1 ms:\n" + "\n".join(lines))
    assert not failures, failures


def test_the_right_limit_reference_is_fmpys_co_simulation_read_before_the_step(fmu_path):
    """right_limits runs the same steps as simulate_fmu's Co-Simulation, so
    the states (q, E_B) are the same bit for bit at every row, and an output
    with feedthrough (F_f) differs only at the rows whose inputs do not
    continue the previous row's motion (the ramp-hold test's corners), where
    simulate_fmu's left limit still has the old velocity's extrapolation."""
    motion, volts, params = ALL["ramp-hold-10mm/s"]()
    end = motion.end_time
    tab = table(motion, volts, 0.0, end, False)
    names = ("q", "E_B", "F_f")
    right = right_limits(str(fmu_path), tab, 1e-8, params, names)
    left = simulate_fmu(str(fmu_path), fmi_type="CoSimulation", relative_tolerance=1e-8, start_time=0.0,
                        stop_time=end, output_interval=1e-3, input=tab, start_values=params,
                        logger=lambda *a: None, output=list(names))
    n = min(len(right), len(left))
    right, left = right[:n], left[:n]
    assert np.allclose(left["time"], right["time"], rtol=0, atol=1e-9)
    assert np.array_equal(right["q"], left["q"]) and np.array_equal(right["E_B"], left["E_B"])
    h = np.diff(tab["time"][:n])
    x_extrapolated = tab["x"][:n - 1] + tab["v"][:n - 1] * h + 0.5 * tab["a"][:n - 1] * h * h
    # np.isclose, not equality, for v: the table's v and the extrapolation differ by rounding
    continues = np.r_[True, (np.abs(x_extrapolated - tab["x"][1:n]) < 1e-12)
                      & np.isclose(tab["v"][1:n], tab["v"][:n - 1] + tab["a"][:n - 1] * h, rtol=1e-12, atol=1e-15)]
    scale = np.ptp(right["F_f"])
    same = np.abs(right["F_f"] - left["F_f"]) <= 1e-9 * scale
    assert np.all(same[continues]), np.nonzero(~same & continues)[0][:5]
    # a corner between two rows (the ramp's end, 2.2 s) moves x off the
    # extrapolation by micrometres; one on a row changes only v, on which F_f
    # does not depend
    corners = np.nonzero(~continues)[0]
    off = np.abs(right["F_f"] - left["F_f"])[corners]
    assert len(corners) == 3 and off[0] > 1e-3 * scale and np.all(off[1:] <= 1e-9 * scale), (corners, off / scale)
