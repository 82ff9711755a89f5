"""Co-Simulation steps that end inside one of CVODE's internal steps.

CVODE integrates past t + h on the step's input trajectory and the state at
t + h is interpolated (instance.c, lookahead_horizon; README, Performance).
Shown here:
- the outputs stay within the tolerance's scale of tight-tolerance runs
  (tolerance 1e-12) on the seed's work cycles, the ramp-hold tests, voltage
  steps and jumps of the acceleration, at 1 ms and 10 ms steps;
- a step that continues the trajectory needs no internal step of its own,
  and one that contradicts it (a jump) restarts at its start from the
  interpolated state: bit for bit what restoring that state restarts from;
- the results do not depend on whether the master declares a stop time.
Discard, state round trips, serialization and early return keep their own
tests (test_fmi_behaviour.py, test_instances.py, test_bounded_work.py).
"""

from __future__ import annotations

import numpy as np
import pytest

from fmi_driver import OK, Driver
from deasim import Actuator, MotionProfile, VoltageProfile
from deasim.experiments.scenarios import MM, ramp_hold_motion, work_cycle_profiles

OUTPUTS = ("F_a", "F_f", "F_ve", "F_em", "q", "V_DE", "i_B", "sigma_ve", "E_B", "E_RE", "E_RL", "W_em")
TIGHT = 1e-12
# the tolerance's scale: every output within SCALE * rtol of its range.  The
# tolerance bounds CVODE's local error per internal step; over a cycle of a
# few hundred steps the global error is a small multiple of it (stopping at
# every t + h, as before, gave up to 13 rtol at 1e-6 and 50 rtol at 1e-8).
SCALE = 20.0


def cases() -> dict[str, tuple[MotionProfile, VoltageProfile, dict, float]]:
    work6 = work_cycle_profiles(voltage=6000.0)[:2]
    work4 = work_cycle_profiles(voltage=4000.0)[:2]
    film = {"frame.enabled": False}
    return {
        "work-cycle-6kV": (*work6, {}, 0.0),
        "work-cycle-4kV": (*work4, {}, 0.0),
        "ramp-hold-10mm/s": (ramp_hold_motion(10 * MM, hold=10.0), VoltageProfile.constant(4000.0), film, 0.0),
        "ramp-hold-1mm/s": (ramp_hold_motion(1 * MM, hold=10.0), VoltageProfile.constant(4000.0), film, 0.0),
        "voltage-steps": (MotionProfile(0.025).hold(3.0),
                          VoltageProfile(0.0).set(0.2, 4000.0).set(1.0, 6000.0).set(2.0, 0.0), {}, 0.0),
        # trapezoidal moves: a jumps at every phase change, inside the cycle
        "jumps-of-a": (MotionProfile(0.014).move(0.030, 2e-3, 4e-3).move(0.020, 5e-3, 50e-3).hold(1.0),
                       VoltageProfile.constant(5000.0), {}, 0.0),
    }


CASES = cases()


@pytest.fixture(scope="module")
def tight_runs():
    """Each case at tolerance 1e-12, on the 1 ms and 10 ms grids."""
    runs = {}
    for name, (motion, volts, params, _) in CASES.items():
        with Actuator(tolerance=TIGHT, **params) as act:
            for dt in (1e-3, 1e-2):
                runs[name, dt] = act.run(motion, volts, dt=dt, outputs=OUTPUTS)
    return runs


@pytest.mark.parametrize("rtol", [1e-6, 1e-8])
@pytest.mark.parametrize("dt", [1e-3, 1e-2])
@pytest.mark.parametrize("case", list(CASES))
def test_outputs_stay_within_the_tolerance_scale_of_tight_runs(tight_runs, case, dt, rtol):
    motion, volts, params, _ = CASES[case]
    with Actuator(tolerance=rtol, **params) as act:
        res = act.run(motion, volts, dt=dt, outputs=OUTPUTS)
        stats = act.solver_stats()
    ref = tight_runs[case, dt]
    steps = len(res) - 1
    # the stepping under test: on the long, smooth work cycles far fewer
    # internal steps than doSteps of 1 ms (stopping at every t + h took one
    # or more per doStep)
    if dt == 1e-3 and case.startswith("work-cycle"):
        assert stats["steps"] < 0.1 * steps, stats
    for name in OUTPUTS:
        scale = float(np.ptp(ref[name]))
        if scale == 0.0:
            assert np.array_equal(res[name], ref[name]), name
            continue
        err = float(np.max(np.abs(res[name] - ref[name]))) / scale
        assert err <= SCALE * rtol, f"{case}, {name}: {err:.3g} of range > {SCALE:g} rtol = {SCALE * rtol:.3g}"


def stepped(driver: Driver, t0: float, t1: float, h: float, inputs: dict[str, float]) -> list[list[float]]:
    """Steps of h from t0 to t1 with the inputs set before each (a held
    position and voltage: the trajectory continues)."""
    rows = []
    n = int(round((t1 - t0) / h))
    for k in range(n):
        assert driver.set_real(inputs) == OK
        assert driver.step(t0 + k * h, h) == OK
        rows.append(driver.get_real(list(OUTPUTS)))
    return rows


def accelerating(driver: Driver, t0: float, h: float, accel: float, n: int = 50) -> list[list[float]]:
    """n steps of h from t0 on x = 0.02 + accel (t - t0)^2 / 2, set as a
    master samples it (x, v and a at each step's start)."""
    rows = []
    for k in range(n):
        tau = k * h
        assert driver.set_real({"V_B": 4000.0, "x": 0.02 + 0.5 * accel * tau * tau, "v": accel * tau,
                                "a": accel}) == OK
        assert driver.step(t0 + tau, h) == OK
        rows.append(driver.get_real(list(OUTPUTS)))
    return rows


def test_a_jump_restarts_at_the_step_end_from_the_interpolated_state(fmu_path):
    """300 steps of 1 ms on a held trajectory need a handful of internal
    steps (the solver ends ahead of t + h); then the acceleration jumps.  The
    FMU restarts once, at the jump, from its state at t + h: the outputs after
    the jump are bit for bit those of a second instance restored to the FMU
    state saved at that instant (which can only restart from the saved,
    interpolated state), and not those of CVODE's state past t + h."""
    h, t_jump = 1e-3, 0.3
    held = {"V_B": 4000.0, "x": 0.02, "v": 0.0, "a": 0.0}
    a = Driver(fmu_path, "fmi2-cs", name="jumped")
    b = Driver(fmu_path, "fmi2-cs", name="restored")
    try:
        for d in (a, b):
            assert d.init(inputs=held, tol=1e-6) == OK
        stepped(a, 0.0, t_jump, h, held)
        steps_before, restarts_before = a.get_int("solver.steps"), a.get_int("solver.restarts")
        assert steps_before < 0.2 * round(t_jump / h), "the solver stopped at every step's end"
        saved = a.get_state()
        assert b.set_state(saved) == OK
        a.free_state(saved)
        accel = 0.5  # the platform starts to accelerate: a jumps, x and v follow the new trajectory
        after_a = accelerating(a, t_jump, h, accel)
        after_b = accelerating(b, t_jump, h, accel)
        assert a.get_int("solver.restarts") == restarts_before + 1
        assert after_a == after_b
        # and it is the trajectory's effect, not a stale one: the film moved
        assert after_a[-1][OUTPUTS.index("F_f")] != after_a[0][OUTPUTS.index("F_f")]
    finally:
        a.free()
        b.free()


def test_a_continued_trajectory_needs_no_restart_and_no_step_per_step(fmu_path):
    """Inputs that continue the trajectory (a ramp, x and v set each step as
    a master samples them) keep CVODE's history: no restart after the first,
    and far fewer internal steps than steps."""
    h, v = 1e-3, 1e-3
    d = Driver(fmu_path, "fmi2-cs", name="ramp")
    try:
        assert d.init(inputs={"V_B": 4000.0, "x": 0.02}, tol=1e-6) == OK
        for k in range(500):
            t = k * h
            assert d.set_real({"V_B": 4000.0, "x": 0.02 + v * t, "v": v, "a": 0.0}) == OK
            assert d.step(t, h) == OK
        assert d.get_int("solver.restarts") == 1
        assert d.get_int("solver.steps") < 250  # stopping at every t + h took at least 500
    finally:
        d.free()


def test_results_do_not_depend_on_a_declared_stop_time(fmu_path):
    """The solver's horizon past t + h ignores stopTime: the same run with
    and without one gives the same bits up to its end."""
    motion, volts, _, _ = CASES["work-cycle-6kV"]
    rows = {}
    for stop in (None, 1.0):
        d = Driver(fmu_path, "fmi2-cs", name=f"stop-{stop}")
        try:
            assert d.setup(1e-6, 0.0, stop) == OK
            assert d.enter_init() == OK
            assert d.set_real({"V_B": 0.0, "x": motion.x_start}) == OK
            assert d.exit_init() == OK
            out = []
            for k in range(1000):
                t = k * 1e-3
                x, v, a = motion.state(t)
                assert d.set_real({"V_B": volts.value(t), "x": x, "v": v, "a": a}) == OK
                assert d.step(t, 1e-3) == OK
                out.append(d.get_real(list(OUTPUTS)))
            rows[stop] = out
        finally:
            d.free()
    assert rows[None] == rows[1.0]
