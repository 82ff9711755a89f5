"""Motion and voltage profiles: exact v and a, breakpoints on the grid."""

from __future__ import annotations

import math

import numpy as np
import pytest

from deasim.runtime.profiles import MotionProfile, VoltageProfile, communication_grid, evaluation_times


def test_ramp_has_exact_constant_velocity_and_lands_on_target():
    p = MotionProfile(0.014).ramp(0.036, 1e-3)
    assert p.end_time == pytest.approx(22.0, rel=1e-12)
    for t in np.linspace(0.0, 21.9, 50):
        x, v, a = p.state(float(t))
        assert v == 1e-3 and a == 0.0
        assert x == pytest.approx(0.014 + 1e-3 * t, rel=1e-14)
    assert p.state(23.0) == (0.036, 0.0, 0.0)
    down = MotionProfile(0.036).ramp(0.029, 1e-3)
    assert down.state(1.0)[1] == -1e-3


def test_trapezoidal_move_is_continuous_in_x_and_v():
    p = MotionProfile(0.014).move(0.036, v_max=0.8e-3, accel=1.6e-3)
    segs = p.segments
    assert [s.a for s in segs] == [1.6e-3, 0.0, -1.6e-3]
    assert segs[0].t1 - segs[0].t0 == pytest.approx(0.5)
    for s0, s1 in zip(segs, segs[1:]):
        assert s1.x0 == pytest.approx(s0.x1, abs=1e-15) and s1.v0 == pytest.approx(s0.v1, abs=1e-15)
    assert segs[1].v0 == pytest.approx(0.8e-3)
    assert p.end_position == 0.036 and segs[-1].v1 == pytest.approx(0.0, abs=1e-18)
    # v is the derivative of x and a the derivative of v, everywhere
    for t in np.linspace(0.01, p.end_time - 0.01, 97):
        h = 1e-6
        x_p, v_p, _ = p.state(float(t) + h)
        x_m, v_m, _ = p.state(float(t) - h)
        x, v, a = p.state(float(t))
        assert (x_p - x_m) / (2 * h) == pytest.approx(v, abs=1e-9)
        if abs(t - 0.5) > 2 * h and abs(t - (p.end_time - 0.5)) > 2 * h:
            assert (v_p - v_m) / (2 * h) == pytest.approx(a, abs=1e-7)


def test_short_move_is_triangular():
    p = MotionProfile(0.0).move(0.001, v_max=1.0, accel=1.0)
    assert len(p.segments) == 2
    assert p.segments[0].v1 == pytest.approx(math.sqrt(0.001))
    assert p.end_position == 0.001


def test_step_is_a_jump_at_the_end_time():
    p = MotionProfile(0.02).hold(1.0).step(0.03).hold(1.0)
    assert p.state(0.999)[0] == 0.02 and p.state(1.0)[0] == 0.03
    assert p.state_before(1.0)[0] == 0.02
    assert 1.0 in p.breakpoints()


def test_samples_give_piecewise_constant_velocity(tmp_path):
    path = tmp_path / "motion.csv"
    path.write_text("time,x\n0,0.014\n1,0.016\n3,0.015\n")
    p = MotionProfile.from_csv(path)
    assert p.state(0.5) == pytest.approx((0.015, 0.002, 0.0))
    assert p.state(2.0) == pytest.approx((0.0155, -0.0005, 0.0))
    with pytest.raises(ValueError, match="missing column"):
        MotionProfile.from_csv(path, x_column="position")
    with pytest.raises(ValueError, match="increase strictly"):
        MotionProfile.from_samples([0, 1, 1], [0.01, 0.02, 0.03])


def test_voltage_square_wave_and_breakpoints():
    v = VoltageProfile.square_wave(4000.0, period=2.0, cycles=3, duty=0.25)
    assert v.breakpoints() == [0.0, 0.5, 2.0, 2.5, 4.0, 4.5]
    assert v.value(0.0) == 4000.0 and v.value(0.49) == 4000.0 and v.value(0.5) == 0.0
    assert v.value_before(0.5) == 4000.0 and v.value(-1.0) == 0.0
    with pytest.raises(ValueError, match="before the previous one"):
        VoltageProfile().set(2.0, 1.0).set(1.0, 0.0)


def test_bad_profile_values_are_refused_with_the_value():
    with pytest.raises(ValueError, match=r"speed = -1 m/s is out of range"):
        MotionProfile(0.014).ramp(0.02, -1)
    with pytest.raises(ValueError, match="x_start = nan"):
        MotionProfile(float("nan"))


def test_grid_holds_every_breakpoint_and_snaps_rounding_twins():
    grid = communication_grid(0.0, 3.0, 0.25, [0.1, 1.0 + 1e-15, 2.9])
    assert 0.1 in grid and 2.9 in grid
    assert grid[0] == 0.0 and grid[-1] == 3.0
    assert np.sum(np.abs(grid - 1.0) < 1e-9) == 1  # the regular point stands for its twin
    ev = evaluation_times(grid, [0.1, 1.0 + 1e-15, 2.9], 0.25)
    assert ev[list(grid).index(1.0)] == 1.0 + 1e-15  # and the profile is read after the switch
    assert np.all(np.diff(grid) > 0)
    # a voltage switch a hair after a regular point takes effect at that point
    v = VoltageProfile(0.0).set(28.000000000000004, 4000.0)
    g = communication_grid(0.0, 30.0, 0.01, v.breakpoints())
    e = evaluation_times(g, v.breakpoints(), 0.01)
    k = int(np.argmin(np.abs(g - 28.0)))
    assert v.value(float(e[k])) == 4000.0 and v.value(float(g[k - 1])) == 0.0
    # two breakpoints at the same instant (a switch at 3.0 and a ramp's end a hair later): the latest wins
    m = MotionProfile(0.028, 1.0).ramp(0.022, 3e-3).hold(2.0)
    assert m.breakpoints()[1] != 3.0
    bps = m.breakpoints() + [3.0]
    g = communication_grid(0.0, 5.0, 0.02, bps)
    e = evaluation_times(g, bps, 0.02)
    k = int(np.argmin(np.abs(g - 3.0)))
    assert m.state(float(e[k])) == (0.022, 0.0, 0.0)


def test_profiles_evaluated_in_one_pass_give_the_same_bits_as_one_at_a_time():
    """MotionProfile.states and VoltageProfile.values (what a run feeds the
    FMU) are `state` and `value` element by element, bit for bit: at every
    segment boundary, on both sides of it, before the start and after the end."""
    motion = (MotionProfile(0.014, t_start=0.2).hold(0.3).move(0.036, 0.8e-3, 1.6e-3).step(0.030)
              .ramp(0.020, 1e-3).hold(0.5))
    volts = VoltageProfile(100.0).set(0.2, 4000.0).set(0.2, 5000.0).set(3.3, 0.0).set(20.0, 2500.0)
    edges = np.array(motion.breakpoints() + volts.breakpoints())
    t = np.concatenate([np.linspace(0.0, motion.end_time + 1.0, 3001), edges, np.nextafter(edges, -np.inf),
                        np.nextafter(edges, np.inf)])
    states = motion.states(t)
    values = volts.values(t)
    for k, tk in enumerate(map(float, t)):
        assert tuple(states[k]) == motion.state(tk), tk
        assert values[k] == volts.value(tk), tk


def test_evaluation_times_take_the_latest_breakpoint_at_each_grid_point():
    """A breakpoint a hair after a regular point is read at that point (and
    the latest of several such), every other point evaluates at itself."""
    dt = 0.01
    grid = communication_grid(0.0, 1.0, dt, [0.5 + 1e-13, 0.5 + 2e-13, 0.7 - 1e-13, 0.255])
    eval_t = evaluation_times(grid, [0.5 + 1e-13, 0.5 + 2e-13, 0.7 - 1e-13, 0.255], dt)
    expected = grid.copy()
    expected[np.argmin(np.abs(grid - 0.5))] = 0.5 + 2e-13
    assert np.array_equal(eval_t, expected)
    assert 0.255 in grid and 0.255 in eval_t
