"""No NaN or infinity behind an OK status: whatever the FMU hands out
(outputs after every call, the initial state, restored states) is finite, or
the call says it is not; the frame at the ends of its reach, values that
would overflow, forged states, inputs that differ by rounding, and valid
runs with switching inputs at any step size and tolerance."""

from __future__ import annotations

import ctypes
import math
import os
import struct

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings

from hypothesis_profiles import examples
from hypothesis import strategies as st

from deasim import MotionProfile, VoltageProfile
from deasim.runtime.fmu import CoSimInstance
from deasim.runtime.resources import default_fmu_path
from deasim.experiments.scenarios import work_cycle_profiles
from fmi_driver import DISCARD, ERROR, OK, WARNING, RawFMU
from deasim.runtime.resources import default_parameters

PARAMS = default_parameters()
FMU = default_fmu_path()


def real_outputs(f: RawFMU) -> list[str]:
    return [n for n, v in f.var.items() if v.causality == "output" and v.type == "Real"]


def read_all(f: RawFMU) -> tuple[int, list[float]]:
    """Every Real output, and the status fmi2GetReal gave with them."""
    names = real_outputs(f)
    n = len(names)
    vrs = (ctypes.c_uint * n)(*(f.vr[k] for k in names))
    vals = (ctypes.c_double * n)()
    status = f.call("fmi2GetReal", vrs, ctypes.c_size_t(n), vals)
    return status, list(vals)


def assert_never_nan_behind_ok(f: RawFMU, status: int, where: str) -> None:
    """After a call that returned `status`: if it was OK, every output is
    finite and fmi2GetReal says OK too; whatever it was, fmi2GetReal never
    hands out a non-finite value with OK."""
    got, values = read_all(f)
    if got == OK:
        bad = [n for n, v in zip(real_outputs(f), values) if not math.isfinite(v)]
        assert not bad, f"{where}: fmi2GetReal returned OK with non-finite {bad}"
    if status in (OK, WARNING) and got == OK:
        assert all(math.isfinite(v) for v in values), where


# -- the frame at the ends of its reach ---------------------------------------------


def frame(r_c: float, r_r: float, r_s0: float) -> dict[str, float]:
    return {"frame.r_c": r_c, "frame.r_r": r_r, "frame.r_s0": r_s0}


@pytest.mark.parametrize("params,x,fragment", [
    # a linkage sized to end exactly at the stroke: r_c + r_r is 0.036000000000000004 in doubles, the start 0.036
    (frame(0.02, 0.016, 0.03), 0.036, "input x = 0.036 m is out of range: the frame (r_c = 0.02 m, r_r = 0.016 m)"),
    # a start one ulp inside the end of the reach
    (frame(0.02, 0.016, 0.03), math.nextafter(0.02 + 0.016, 0.0), "reaches (0.012, 0.036) m"),
    # the start exactly at the short end, where a crank longer than the rod folds: sqrt(r_c^2 - r_r^2)
    (frame(0.02, 0.016, 0.03), 0.012, "input x = 0.012 m is out of range"),
    # a rod longer than the crank: the short end |r_r - r_c|, one ulp inside
    (frame(0.016, 0.02, 0.03), math.nextafter(0.004, 1.0), "reaches (0.004, 0.036) m"),
    # crank longer than the rod: the fold limit sqrt(r_c^2 - r_r^2) = 0.04, and one ulp past it
    (frame(0.05, 0.03, 0.06), 0.04, "reaches (0.04, 0.08) m"),
    (frame(0.05, 0.03, 0.06), math.nextafter(0.04, 1.0), "reaches (0.04, 0.08) m"),
    # the undeflected frame at the end of the reach
    (frame(0.02, 0.016, 0.036), 0.02, "frame.r_s0 = 0.036 m is out of range: links frame.r_c = 0.02 m and frame.r_r = 0.016 m"),
])
def test_a_reach_that_only_touches_the_position_is_refused_at_initialisation(params, x, fragment):
    f = RawFMU(FMU)
    try:
        assert f.init(params=params, inputs={"x": x}) == ERROR
        msgs = f.messages(ERROR)
        assert any(fragment in m for m in msgs), msgs
        assert any("1e-06 (r_c + r_r)" in m and "allowed range is [" in m for m in msgs), msgs
        assert_never_nan_behind_ok(f, ERROR, "after the refused initialisation")
    finally:
        f.free()


def pin_energy(x: float, r_c: float, r_r: float, r_s0: float, K: tuple[float, float, float]) -> float:
    """Joint energy of both halves from the pin positions (independent of eq. 29)."""
    def angles(rs: float) -> tuple[float, float, float]:
        th_c = math.acos((rs * rs + r_c * r_c - r_r * r_r) / (2 * rs * r_c))
        th_r = math.atan2(-r_c * math.sin(th_c), rs - r_c * math.cos(th_c))
        return th_c, th_c - th_r, th_r
    a, a0 = angles(x), angles(r_s0)
    return sum(k * (u - u0) ** 2 for k, u, u0 in zip(K, a, a0))


@pytest.mark.parametrize("end,r_c,r_r", [("stretched", 0.02, 0.016), ("folded crank", 0.02, 0.016),
                                         ("short", 0.016, 0.02)])
def test_just_inside_the_margin_the_frame_force_is_finite_and_accurate(end, r_c, r_r):
    """At twice the margin from an end, eq. (38) still agrees with the virtual
    work of the springs (the margin keeps eqs. 26-29 accurate)."""
    r_s0, K = 0.03, (0.05, 0.01, 0.2)
    L = r_c + r_r
    x = {"stretched": lambda: L - 2e-6 * L, "folded crank": lambda: math.sqrt(r_c**2 - r_r**2) + 2e-6 * L,
         "short": lambda: (r_r - r_c) + 2e-6 * L}[end]()
    f = RawFMU(FMU)
    try:
        p = {**frame(r_c, r_r, r_s0), "frame.K1": K[0], "frame.K2": K[1], "frame.K3": K[2]}
        assert f.init(params=p, inputs={"x": x}) == OK, f.messages()
        F_s = f.get("F_s")
        assert math.isfinite(F_s)
        m = PARAMS["frame.m_s"] + PARAMS["film.m_eq"]
        h = 1e-9 * L  # well inside the margin on both sides of x
        fd = (pin_energy(x + h, r_c, r_r, r_s0, K) - pin_energy(x - h, r_c, r_r, r_s0, K)) / (2 * h)
        assert F_s - m * 0.0 == pytest.approx(fd, rel=1e-4)
        # and a step that would cross the margin is refused and stays
        f.set_real({"x": x, "v": (1.0 if end == "stretched" else -1.0), "a": 0.0})
        assert f.step(0.0, 0.001) == DISCARD
        assert any("within the step" in m for m in f.messages(DISCARD))
        assert f.get("F_s") == F_s
    finally:
        f.free()


def test_a_step_that_ends_at_the_stroke_end_is_refused():
    """Links sized exactly to the stroke: a ramp that ends at r_c + r_r."""
    f = RawFMU(FMU)
    try:
        assert f.init(params=frame(0.02, 0.016, 0.03), inputs={"x": 0.030}) == OK
        f.set_real({"x": 0.030, "v": 0.006 / 0.1})  # reaches 0.036 at t = 0.1 s
        assert f.step(0.0, 0.1) == DISCARD
        assert any("largest position within the step" in m for m in f.messages(DISCARD))
        assert_never_nan_behind_ok(f, DISCARD, "after the refused step")
    finally:
        f.free()


# -- values that are allowed but absurd: the derived bounds -----------------------------


@pytest.mark.parametrize("params,inputs,fragment", [
    ({"ogden.alpha1": 1e9}, {"x": 0.02}, "ogden.alpha1 = 1e+09 is out of range: allowed range is [0, "),
    ({"ogden.alpha2": 400.0}, {"x": 0.02}, "ogden.alpha2 = 400 is out of range: allowed range is [0, "),
    ({"ogden.mu1": -1e5, "ogden.alpha1": -300.0}, {"x": 0.02}, "ogden.alpha1 = -300 is out of range: allowed range is [-"),
    ({"ogden.mu1": 1e305}, {"x": 0.02}, "ogden.mu1 = 1e+305 Pa is out of range"),
    ({"film.eps_r": 1e300}, {"x": 0.02, "V_B": 4000.0}, "film.eps_r = 1e+300 and film.E_breakdown = 3e+08 V/m are out of range"),
    ({"film.E_breakdown": 1e300}, {"x": 0.02}, "allowed range of film.eps_r is [1, "),
    ({}, {"x": 0.02, "V_B": 1e300}, "input V_B = 1e+300 V is out of range: allowed range is [-"),
    ({}, {"x": 0.02, "V_B": -1e200}, "input V_B = -1e+200 V is out of range"),
    ({"frame.enabled": False}, {"x": 1e-300}, "input x = 1e-300 m is out of range: allowed range is ["),
    ({"frame.enabled": False}, {"x": 1e300}, "input x = 1e+300 m is out of range: allowed range is ["),
    ({"frame.enabled": False, "ogden.alpha1": 1e9}, {"x": 0.02}, "ogden.mu1 lambda^ogden.alpha1 of eq. 13"),
    ({"frame.enabled": False, "film.z_ref": 1e-300}, {"x": 0.02}, "input x = 0.02 m is out of range"),
    ({"film.z_ref": 1e300}, {"x": 0.02}, "out of range"),
    ({"g": 1e308, "frame.m_s": 1e10}, {"x": 0.02}, "= inf is not finite at V_B = 0 V, x = 0.02 m"),
])
def test_overflow_is_refused_at_initialisation_with_the_allowed_range(params, inputs, fragment):
    f = RawFMU(FMU)
    try:
        assert f.init(params=params, inputs=inputs) == ERROR
        msgs = f.messages(ERROR)
        assert any(fragment in m for m in msgs), msgs
        assert_never_nan_behind_ok(f, ERROR, "after the refused initialisation")
    finally:
        f.free()


def test_the_ogden_bound_is_the_largest_exponent_that_stays_finite():
    """The bound in the message is derived, not guessed: just below it the
    model initialises and its outputs are finite, just above it is refused."""
    f = RawFMU(FMU)
    try:
        assert f.init(params={"ogden.alpha2": 400.0}, inputs={"x": 0.02}) == ERROR
        msg = next(m for m in f.messages(ERROR) if "ogden.alpha2 = 400" in m)
        bound = float(msg.split("allowed range is [0, ")[1].split("]")[0])
    finally:
        f.free()
    mu2 = PARAMS["ogden.mu2"]
    r_hi = PARAMS["frame.r_c"] + PARAMS["frame.r_r"]
    lam = r_hi * (1 - 1e-6) / PARAMS["film.x_ref"]
    assert bound == pytest.approx(math.log(2.0**1000 / mu2) / math.log(lam), rel=1e-5)
    for alpha, expect in ((bound * 0.999, OK), (bound * 1.001, ERROR)):
        f = RawFMU(FMU)
        try:
            assert f.init(params={"ogden.alpha2": alpha, "ogden.mu2": mu2}, inputs={"x": r_hi * 0.99}) == expect, f.messages()
            assert_never_nan_behind_ok(f, expect, f"alpha2 = {alpha}")
        finally:
            f.free()


@pytest.mark.parametrize("inputs,fragment", [
    ({"V_B": 1e300}, "input V_B = 1e+300 V is out of range"),
    ({"x": 1e300}, "input x = 1e+300 m is out of range"),
    ({"x": 1e-300}, "input x = 1e-300 m is out of range"),
    ({"a": 1e308}, "largest position within the step"),
    ({"v": 1e300}, "largest position within the step"),
])
def test_overflowing_inputs_warn_in_get_and_are_discarded_in_a_step(inputs, fragment):
    f = RawFMU(FMU)
    try:
        p = {"frame.enabled": "x" not in inputs, "frame.m_s": 1e2}
        assert f.init(params=p, inputs={"x": 0.02}) == OK
        saved = f.get_state()
        good = read_all(f)[1]
        f.set_real(inputs)
        status, values = read_all(f)
        if status != OK:
            assert status == WARNING and values == good  # stale, finite, and said so
        assert all(math.isfinite(v) for v in values)
        assert f.step(0.0, 0.01) == DISCARD
        assert any(fragment in m for m in f.messages(DISCARD)), f.messages()
        assert f.real_status() == (OK, 0.0)
        assert f.recover(saved) == OK
        f.free_state(saved)
        f.set_real({"x": 0.02, "v": 0.0, "a": 0.0, "V_B": 0.0})
        assert f.step(0.0, 0.01) == OK
        assert_never_nan_behind_ok(f, OK, "after the recovery")
    finally:
        f.free()


def test_a_step_whose_energy_integral_overflows_is_discarded_not_ok():
    """V_B at its limit: the power is finite, its integral over a long step
    is not; the step is discarded and the FMU stays at its start."""
    f = RawFMU(FMU)
    try:
        assert f.init(params={"frame.enabled": False, "elec.R_E": 1.0, "elec.R_L": 1.0}, inputs={"x": 0.02}) == OK
        saved = f.get_state()
        f.set_real({"V_B": 1e160})
        assert f.step(0.0, 1.0) == DISCARD
        msg = next(m for m in f.messages(DISCARD) if "input V_B = 1e+160 V is out of range" in m)
        limit = float(msg.split("allowed range is [-")[1].split(",")[0])
        assert f.recover(saved) == OK
        f.free_state(saved)
        f.set_real({"V_B": 0.9 * limit})  # the source power V_B^2 / (R_E + R_L) is finite, ~ 2^1000 W
        assert f.step(0.0, 1e-3) in (OK, WARNING)
        assert_never_nan_behind_ok(f, OK, "after a short step at the limit")
        st_ = f.step(1e-3, 1e9)  # its integral over 1e9 s is not
        assert st_ == DISCARD and any("not finite" in m for m in f.messages(DISCARD)), f.messages()[-2:]
        assert f.real_status() == (OK, 1e-3)
        assert_never_nan_behind_ok(f, st_, "after the refused long step")
    finally:
        f.free()


# -- restored states -------------------------------------------------------------------

from fmu_state_blob import HEADER, forge  # noqa: E402



def replace_double(payload: bytes, old: float, new: float) -> bytes:
    a, b = struct.pack("<d", old), struct.pack("<d", new)
    assert a in payload, f"{old} not found in the state"
    return payload.replace(a, b)


@pytest.fixture
def saved():
    """A running instance after a few steps and its serialized state; the
    values replaced below are chosen to be unique in the state."""
    f = RawFMU(FMU)
    assert f.init(params={"elec.R_E": 123456.789}, inputs={"x": 0.0211}) == OK
    t = 0.0
    for k in range(5):
        f.set_real({"x": 0.0211 + 1e-4 * k, "v": 0.0, "a": 0.0, "V_B": 3210.5})
        assert f.step(t, 0.0375) == OK
        t += 0.0375
    s = f.get_state()
    blob = f.serialize(s)
    yield f, blob, t
    f.free_state(s)
    f.free()


@pytest.mark.parametrize("edit,fragment", [
    (lambda p, t: replace_double(p, 123456.789, -1.0), "elec.R_E = -1 is out of range"),
    (lambda p, t: replace_double(p, 123456.789, math.nan), "elec.R_E = nan is out of range"),
    (lambda p, t: replace_double(p, PARAMS["prony.c1"], 0.95), "prony.c1 + prony.c2"),
    (lambda p, t: replace_double(p, t, math.nan), "are not finite"),
    (lambda p, t: replace_double(p, t, -1.0), "out of order"),
    (lambda p, t: replace_double(p, PARAMS["frame.r_s0"], 1.0), "frame.r_s0 = 1 m is out of range"),
])
def test_a_forged_state_is_refused_by_deserialize_and_set(saved, edit, fragment):
    f, blob, t = saved
    bad = forge(blob, edit(blob[HEADER.size:], t))
    before = read_all(f)
    st_, s = f.deserialize(bad)
    assert st_ == ERROR
    assert any(fragment in m for m in f.messages(ERROR)), f.messages(ERROR)[-2:]
    assert read_all(f) == before  # the instance is as it was
    assert f.step(t, 0.01) == OK


def test_a_forged_non_finite_solver_state_is_refused(saved):
    f, blob, t = saved
    payload = blob[HEADER.size:]
    E_B = f.get("E_B")  # held in the solver state and among the saved outputs
    bad = forge(blob, replace_double(payload, E_B, math.inf))
    st_, _ = f.deserialize(bad)
    assert st_ == ERROR
    assert any("not finite" in m for m in f.messages(ERROR)), f.messages(ERROR)[-2:]


@settings(max_examples=examples(150), suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(offset=st.integers(0, 10_000), raw=st.binary(min_size=1, max_size=8))
def test_any_edited_state_is_refused_or_restores_to_finite_outputs(saved, offset, raw):
    """Bytes changed anywhere in the payload, checksum recomputed: the FMU
    refuses the state, or it restores it and every output it then hands out
    with OK (and after a step) is finite."""
    f, blob, t = saved
    payload = bytearray(blob[HEADER.size:])
    offset %= len(payload)
    payload[offset:offset + len(raw)] = raw
    st_, s = f.deserialize(forge(blob, bytes(payload[:len(blob) - HEADER.size])))
    if st_ != OK:
        assert st_ == ERROR and f.messages(ERROR)
        return
    st2 = f.set_state(s)
    f.free_state(s)
    if st2 != OK:
        assert st2 == ERROR
        return
    assert_never_nan_behind_ok(f, OK, "after the restore")
    _, now = f.real_status() if f.real_status()[0] == OK else (0, t)
    st3 = f.step(now, 0.01)
    assert_never_nan_behind_ok(f, st3, "after a step from the restored state")


# -- inputs that differ by rounding continue the step ----------------------------------


def drive(motion: MotionProfile, volts: VoltageProfile, dt: float, tol: float, perturb: float = 0.0,
          seed: int = 0) -> tuple[np.ndarray, int]:
    """The FMU driven along the profiles at communication step dt (the
    profiles sampled at each step's start), every input multiplied by
    (1 + perturb * r) with r = +-1 at random each step; every step must
    return OK or Warning (deasim's step loop raises FMUError on anything
    else, with the FMU's messages)."""
    rng = np.random.default_rng(seed)
    names = ["F_a", "F_f", "F_ve", "F_em", "q", "i_B", "E_B", "W_em"]
    n = int(round((motion.end_time - motion.t_start) / dt))
    ts = motion.t_start + dt * np.arange(n)
    inputs = np.column_stack([volts.values(ts), motion.states(ts)])
    inputs *= 1 + perturb * rng.choice([-1.0, 1.0], inputs.shape)
    inst = CoSimInstance(FMU)
    try:
        inst.initialize(tol, motion.t_start, {}, {"x": motion.x_start, "V_B": volts.initial})
        rows = np.empty((n, len(names)))
        inst.step_loop(["V_B", "x", "v", "a"], names)(ts.tolist(), [dt] * n, inputs, rows)
        return rows, inst.get_integers(["solver.restarts"])[0]
    finally:
        inst.free()


@pytest.mark.parametrize("tol,within", [(1e-12, 1e-9), (1e-9, 1e-6)])
def test_inputs_perturbed_by_rounding_give_the_same_run_and_no_extra_restarts(tol, within):
    """At tolerance 1e-12 the solver's own error is below 1e-10 of range, so
    the 1e-9 bound tests the continuation (a restart at every perturbed step
    would show); at 1e-9 the runs agree to the solver's accuracy."""
    motion, volts, _ = work_cycle_profiles(2e-3, 6000.0)
    exact, r_exact = drive(motion, volts, 0.01, tol)
    noisy, r_noisy = drive(motion, volts, 0.01, tol, perturb=1e-15)
    assert r_noisy == r_exact <= 8  # the cycle's own switches only
    scale = np.ptp(exact, axis=0)
    worst = float(np.max(np.abs(noisy - exact) / scale))
    assert worst <= within, worst
    print(f"tolerance {tol:g}: restarts {r_exact} (exact) and {r_noisy} (perturbed by 1e-15); worst difference "
          f"{worst:.2g} of range")


# -- valid inputs never make a step fail ------------------------------------------------


def switching_profiles(voltage: float, dt: float) -> tuple[MotionProfile, VoltageProfile]:
    """The default work cycle at 2 mm/s, then steps in v (ramps), in a
    (trapezoidal moves) and a voltage square wave, with switches that fall
    on and between communication points."""
    motion, volts, t_open = work_cycle_profiles(2e-3, voltage)
    t0 = motion.end_time
    motion.ramp(0.020, 3e-3).move(0.030, 4e-3, 0.03).hold(0.37 * dt + 0.1).ramp(0.016, 1e-3).move(0.025, 1e-2, 0.2)
    for k in range(6):  # on and off every 0.61 s, mostly between communication points
        volts.set(t0 + 0.61 * k, voltage if k % 2 == 0 else 0.0)
    return motion, volts


@pytest.mark.parametrize("voltage", [4000.0, 6000.0])
@pytest.mark.parametrize("dt", [0.001, 0.013, 0.05, 0.25])
def test_every_step_succeeds_at_every_step_size_and_tolerance(voltage, dt):
    motion, volts = switching_profiles(voltage, dt)
    for tol in (1e-10, 1e-8, 1e-6, 1e-4):
        if dt == 0.001 and tol < 1e-8:
            continue  # the finest steps at the tightest tolerance add time, not coverage
        drive(motion, volts, dt, tol)


def test_a_jump_of_a_at_0_05_s_steps_and_tolerance_1e_9_is_not_discarded():
    """6 kV at t = 0.2 s, at rest at 14 mm until 0.5 s, then 0.01 m/s2 towards
    10 mm/s, 0.05 s steps, tolerance 1e-9 (it used to be discarded at 0.5 s)."""
    motion = MotionProfile(0.014).hold(0.5).move(0.036, 0.01, 0.01)
    volts = VoltageProfile(0.0).set(0.2, 6000.0)
    rows, restarts = drive(motion, volts, 0.05, 1e-9)
    assert rows.shape[0] > 20 and np.all(np.isfinite(rows))


# -- property: random parameters and inputs never give a NaN behind OK ------------------

RANGES = {
    "film.x_ref": "pos", "film.y_ref": "pos", "film.z_ref": "pos", "film.lambda_p": "ge1", "film.eps_r": "ge1",
    "film.m_eq": "pos", "film.E_breakdown": "pos", "elec.R_E": "pos", "elec.R_L": "pos",
    "ogden.mu1": "any", "ogden.alpha1": "any", "ogden.mu2": "any", "ogden.alpha2": "any",
    "prony.c1": "frac", "prony.nu1": "pos", "prony.c2": "frac", "prony.nu2": "pos",
    "frame.r_c": "pos", "frame.r_r": "pos", "frame.r_s0": "pos", "frame.K1": "nonneg", "frame.K2": "nonneg",
    "frame.K3": "nonneg", "frame.m_s": "pos", "g": "any", "solver.h_max": "nonneg",
}


def log_uniform(kind: str) -> st.SearchStrategy[float]:
    """Log-uniform over a parameter's allowed range (its decades, 1e-307 to 1e308)."""
    mag = {"pos": st.floats(-307, 308), "nonneg": st.floats(-307, 308), "ge1": st.floats(0, 308),
           "frac": st.floats(-307, 0), "any": st.floats(-307, 308)}[kind]
    value = mag.map(lambda e: 10.0 ** e)
    if kind == "any":
        return st.tuples(value, st.sampled_from([-1.0, 1.0])).map(lambda p: p[0] * p[1])
    if kind == "nonneg":
        return st.one_of(value, st.just(0.0))
    return value


# a few parameters drawn over their whole allowed range at a time, the others
# at their defaults, so that many sets pass initialisation and get stepped
PARAM_SETS = st.lists(st.sampled_from(sorted(RANGES)), max_size=4, unique=True).flatmap(
    lambda names: st.fixed_dictionaries({n: log_uniform(RANGES[n]) for n in names})).flatmap(
    lambda d: st.booleans().map(lambda frame_on: d if frame_on else {**d, "frame.enabled": False}))
WILD = st.one_of(st.floats(-307, 308).map(lambda e: 10.0 ** e), st.floats(-307, 308).map(lambda e: -(10.0 ** e)),
                 st.sampled_from([0.0, math.nan, math.inf, -math.inf]))


def mostly(usual: st.SearchStrategy[float]) -> st.SearchStrategy[float]:
    """Values of real use most of the time, anything a careless caller may pass otherwise."""
    return st.one_of(usual, usual, usual, WILD)


POSITION = mostly(st.floats(0.01, 0.05))
VOLTAGE = mostly(st.floats(-8000.0, 8000.0))
VELOCITY = mostly(st.floats(-0.05, 0.05))
ACCELERATION = mostly(st.floats(-1.0, 1.0))
SIGNED = VOLTAGE
STEP = st.one_of(st.floats(-4, 0), st.floats(-12, 6)).map(lambda e: 10.0 ** e)
CASES = int(os.environ.get("DEASIM_NAN_CASES", "1000"))


@settings(max_examples=CASES, suppress_health_check=[HealthCheck.too_slow])
@given(params=PARAM_SETS, x0=POSITION, V0=VOLTAGE,
       steps=st.lists(st.tuples(POSITION, VOLTAGE, VELOCITY, ACCELERATION, STEP), min_size=1, max_size=5))
def test_random_parameters_and_inputs_never_give_a_nan_behind_ok(params, x0, V0, steps):
    f = RawFMU(FMU)
    try:
        assert f.setup(1e-6, 0.0) == OK
        for k, v in params.items():
            st_ = f.set_real({k: v}) if k != "frame.enabled" else f.set_bool({k: v})
            assert st_ in (OK, ERROR)
        assert f.call("fmi2EnterInitializationMode") == OK
        f.set_real({"x": x0, "V_B": V0})
        st_ = f.call("fmi2ExitInitializationMode")
        assert_never_nan_behind_ok(f, st_, f"initialisation of {params}")
        event(f"initialisation: {['OK', 'Warning', 'Discard', 'Error'][st_]}")
        if st_ not in (OK, WARNING):
            assert f.messages(ERROR)
            return
        t = 0.0
        for x, V, v, a, h in steps:
            st_ = f.set_real({"x": x, "V_B": V, "v": v, "a": a})
            assert_never_nan_behind_ok(f, st_, "after setting the inputs")
            st_ = f.step(t, h)
            assert_never_nan_behind_ok(f, st_, f"after a step of {h} s")
            event(f"step: {['OK', 'Warning', 'Discard', 'Error'][st_]}")
            if st_ in (OK, WARNING):
                t += h
            else:
                assert st_ in (DISCARD, ERROR) and f.messages(DISCARD)
    finally:
        f.free()
