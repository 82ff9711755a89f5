"""FMI behaviour of one instance: outputs follow inputs, refused values name
themselves, state save and restore, reset, logging."""

from __future__ import annotations

import ctypes
import math

import pytest

import model_reference as ref
from fmi_driver import DISCARD, ERROR, OK, WARNING, RawFMU


def run_steps(f: RawFMU, t0: float, n: int, h: float, x0: float, v: float = 0.0, V: float = 0.0) -> list[list[float]]:
    names = ["F_a", "F_f", "q", "i_B", "F_ve", "E_B"]
    rows = []
    t = t0
    for k in range(n):
        assert f.set_real({"x": x0 + v * (t - t0), "v": v, "V_B": V}) == OK
        assert f.step(t, h) in (OK, WARNING), f.messages()
        t += h
        rows.append(f.get_real(names))
    return rows


def test_outputs_follow_inputs_without_a_step(raw):
    assert raw.init(inputs={"x": 0.02, "V_B": 0.0}) == OK
    assert raw.get("i_B") == 0.0
    raw.set_real({"V_B": 1000.0})
    assert raw.get("i_B") == pytest.approx(1000.0 / ref.p("elec.R_E"), rel=1e-12)  # film still uncharged
    raw.set_real({"x": 0.03})
    assert raw.get("C_DE") == pytest.approx(ref.capacitance(0.03), rel=1e-14)
    f0 = raw.get("F_s")
    raw.set_real({"a": 1.0})
    assert raw.get("F_s") - f0 == pytest.approx(ref.p("frame.m_s") + ref.p("film.m_eq"), rel=1e-12)


def test_initial_state_is_electrical_steady_state(raw):
    assert raw.init(inputs={"x": 0.025, "V_B": 2000.0}) == OK
    C = ref.capacitance(0.025)
    R_E, R_L = ref.p("elec.R_E"), ref.p("elec.R_L")
    assert raw.get("q") == pytest.approx(C * 2000.0 * R_L / (R_E + R_L), rel=1e-14)
    lam = 0.025 / ref.p("film.x_ref")
    c0 = 1 - ref.p("prony.c1") - ref.p("prony.c2")
    assert raw.get("F_ve") == pytest.approx(ref.force_from_stress(0.025, c0 * ref.sigma_e(lam)), rel=1e-12)


@pytest.mark.parametrize("name,value,fragment", [
    ("film.x_ref", -0.005, "film.x_ref = -0.005 is out of range: allowed range is (0, inf)"),
    ("film.z_ref", 0.0, "film.z_ref = 0 is out of range"),
    ("elec.R_E", -1.0, "elec.R_E = -1 is out of range"),
    ("elec.R_L", math.nan, "elec.R_L = nan is out of range"),
    ("film.m_eq", 0.0, "film.m_eq = 0 is out of range"),
    ("frame.m_s", -0.01, "frame.m_s = -0.01 is out of range"),
    ("prony.nu1", 0.0, "prony.nu1 = 0 is out of range"),
    ("prony.c1", -0.1, "prony.c1 = -0.1 is out of range: allowed range is [0, 1]"),
    ("prony.c2", 1.5, "prony.c2 = 1.5 is out of range: allowed range is [0, 1]"),
    ("film.lambda_p", 0.9, "film.lambda_p = 0.9 is out of range: allowed range is [1, inf)"),
    ("frame.K2", -0.001, "frame.K2 = -0.001 is out of range: allowed range is [0, inf)"),
    ("ogden.mu1", math.inf, "ogden.mu1 = inf is out of range"),
])
def test_parameter_out_of_range_is_refused_with_its_name_value_and_range(raw, name, value, fragment):
    assert raw.setup() == OK
    assert raw.set_real({name: value}) == ERROR
    assert any(fragment in m for m in raw.messages(ERROR)), raw.messages()
    assert raw.call("fmi2EnterInitializationMode") == OK
    assert raw.get(name) == float(raw.var[name].start)  # not stored; the instance goes on
    assert raw.call("fmi2ExitInitializationMode") == OK


@pytest.mark.parametrize("params,inputs,fragment", [
    ({"prony.c1": 0.6, "prony.c2": 0.5}, {}, "prony.c1 + prony.c2 = 1.1"),
    ({"frame.r_s0": 0.2}, {}, "frame.r_s0 = 0.2 m is out of range"),
    ({"ogden.mu1": -1e5}, {}, "ogden.mu1 * ogden.alpha1"),
    ({}, {"x": 0.2}, "input x = 0.2 m is out of range"),
    ({"frame.enabled": False}, {"x": -0.01}, "input x = -0.01 m is out of range: allowed range is (0, inf)"),
])
def test_inconsistent_set_is_refused_at_exit_initialization(raw, params, inputs, fragment):
    assert raw.init(params=params, inputs=inputs) == ERROR
    assert any(fragment in m for m in raw.messages(ERROR)), raw.messages()
    # fixable without a new instance
    assert raw.set_real({"x": 0.02}) == OK
    for k in params:
        raw.set_real({k: ref.PARAMS[k]}) if raw.var[k].type == "Real" else raw.set_bool({k: ref.PARAMS[k]})
    assert raw.call("fmi2ExitInitializationMode") == OK


def test_fixed_parameter_cannot_change_after_initialization(raw):
    assert raw.init(inputs={"x": 0.02}) == OK
    assert raw.set_real({"elec.R_E": 2e5}) == ERROR
    assert any("elec.R_E has variability fixed" in m for m in raw.messages(ERROR))
    assert raw.get("elec.R_E") == ref.p("elec.R_E")


def test_input_leaving_the_domain_discards_the_step_and_stays(raw):
    assert raw.init(inputs={"x": 0.02}) == OK
    run_steps(raw, 0.0, 5, 0.01, 0.02)
    saved = raw.get_state()
    # moving out of the frame's reach (it ends at r_r + r_c = 108.9 mm) within the step
    assert raw.set_real({"x": 0.108, "v": 1.0}) == OK
    assert raw.step(0.05, 0.01) == DISCARD
    assert any("largest position within the step" in m and "reaches" in m for m in raw.messages(DISCARD))
    assert raw.real_status() == (OK, pytest.approx(0.05))
    assert raw.bool_status() == (OK, False)
    assert all(math.isfinite(v) for v in raw.get_real(["F_a", "F_f", "q", "i_B"]))
    # stepFailed (FMI 2.0.4, 4.2.4): neither inputs nor a step are taken until a
    # state taken before the step is restored; then the caller goes on from there
    assert raw.set_real({"x": 0.02, "v": 0.0}) == ERROR and raw.step(0.05, 0.01) == ERROR
    assert any("fmi2DoStep is not allowed in mode 'step failed'" in m for m in raw.messages(ERROR)), raw.messages()
    assert raw.set_state(saved) == OK
    raw.free_state(saved)
    assert raw.set_real({"x": 0.02, "v": 0.0}) == OK
    assert raw.step(0.05, 0.01) == OK
    assert raw.real_status() == (OK, pytest.approx(0.06))


def test_non_finite_input_is_never_a_silent_nan(raw):
    assert raw.init(inputs={"x": 0.02}) == OK
    saved = raw.get_state()
    good = raw.get_real(["F_a", "i_B"])
    assert raw.set_real({"x": math.nan}) == WARNING
    assert raw.get_real(["F_a", "i_B"]) == good
    assert raw.step(0.0, 0.01) == DISCARD
    assert any("input x = nan" in m for m in raw.messages(DISCARD))
    assert raw.recover(saved) == OK
    raw.free_state(saved)
    assert raw.set_real({"x": 0.02, "V_B": math.inf}) == WARNING
    assert raw.step(0.0, 0.01) == DISCARD
    assert any("input V_B = inf" in m for m in raw.messages(DISCARD))


@pytest.mark.parametrize("t,h,fragment", [
    (0.0, 0.0, "communicationStepSize = 0 is out of range"),
    (0.0, -0.1, "communicationStepSize = -0.1 is out of range"),
    (0.0, math.nan, "communicationStepSize = nan is out of range"),
    (0.5, 0.1, "is not the FMU's time"),
])
def test_bad_step_arguments_are_errors_that_leave_the_instance_usable(raw, t, h, fragment):
    assert raw.init(inputs={"x": 0.02}) == OK
    assert raw.step(t, h) == ERROR
    assert any(fragment in m for m in raw.messages(ERROR)), raw.messages()
    assert raw.step(0.0, 0.1) == OK


def test_get_and_set_state_reproduce_the_continued_run_bit_for_bit(raw):
    assert raw.init(inputs={"x": 0.014}) == OK
    run_steps(raw, 0.0, 20, 0.05, 0.014, v=1e-3, V=4000.0)
    state = raw.get_state()
    first = run_steps(raw, 1.0, 30, 0.05, 0.015, v=1e-3, V=4000.0)
    assert raw.set_state(state) == OK
    again = run_steps(raw, 1.0, 30, 0.05, 0.015, v=1e-3, V=4000.0)
    assert again == first
    # serialize, deserialize into a fresh instance of the same FMU
    blob = raw.serialize(state)
    other = RawFMU(raw.path)
    try:
        st, s2 = other.deserialize(blob)
        assert st == OK and other.set_state(s2) == OK
        assert run_steps(other, 1.0, 30, 0.05, 0.015, v=1e-3, V=4000.0) == first
        assert other.free_state(s2) == OK
    finally:
        other.free()
    assert raw.free_state(state) == OK and not state.value


def test_damaged_truncated_or_foreign_blobs_are_refused(raw):
    assert raw.init(inputs={"x": 0.02}) == OK
    s = raw.get_state()
    blob = raw.serialize(s)
    st, _ = raw.deserialize(blob[:-8])
    assert st == ERROR and any("wrong size" in m for m in raw.messages(ERROR))
    st, _ = raw.deserialize(blob[:10])
    assert st == ERROR and any("truncated" in m for m in raw.messages(ERROR))
    damaged = bytearray(blob)
    damaged[-20] ^= 0xFF
    st, _ = raw.deserialize(bytes(damaged))
    assert st == ERROR and any("damaged" in m for m in raw.messages(ERROR))
    foreign = bytearray(blob)
    foreign[4] ^= 0x01  # format version
    st, _ = raw.deserialize(bytes(foreign))
    assert st == ERROR and any("another version" in m for m in raw.messages(ERROR))
    st, _ = raw.deserialize(b"garbage" * 40)
    assert st == ERROR and any("bad magic" in m for m in raw.messages(ERROR))
    assert raw.free_state(s) == OK


def test_reset_then_same_run_gives_identical_results(raw):
    def one_run() -> list[list[float]]:
        assert raw.init(inputs={"x": 0.014}) == OK
        return run_steps(raw, 0.0, 40, 0.05, 0.014, v=2e-3, V=4000.0)

    first = one_run()
    assert raw.call("fmi2Reset") == OK
    assert one_run() == first


def test_unknown_references_null_pointers_and_empty_arrays(raw):
    assert raw.init(inputs={"x": 0.02}) == OK
    vals = (ctypes.c_double * 1)()
    bad = (ctypes.c_uint * 1)(9999)
    assert raw.call("fmi2GetReal", bad, ctypes.c_size_t(1), vals) == ERROR
    assert any("unknown value reference 9999" in m for m in raw.messages(ERROR))
    assert raw.call("fmi2GetReal", None, ctypes.c_size_t(1), vals) == ERROR
    assert raw.call("fmi2GetReal", None, ctypes.c_size_t(0), None) == OK
    assert raw.call("fmi2SetReal", None, ctypes.c_size_t(0), None) == OK
    wrong_type = (ctypes.c_uint * 1)(raw.vr["frame.enabled"])
    assert raw.call("fmi2GetReal", wrong_type, ctypes.c_size_t(1), vals) == ERROR
    assert any("is a Boolean, not a Real" in m for m in raw.messages(ERROR))
    out = (ctypes.c_uint * 1)(raw.vr["F_a"])
    assert raw.call("fmi2SetReal", out, ctypes.c_size_t(1), vals) == ERROR
    assert any("F_a is an output" in m for m in raw.messages(ERROR))


def test_model_exchange_and_unprovided_functions_return_error_with_a_message(raw):
    assert raw.init(inputs={"x": 0.02}) == OK
    assert raw.call("fmi2EnterEventMode") == ERROR
    assert raw.call("fmi2SetTime", ctypes.c_double(1.0)) == ERROR
    assert raw.call("fmi2CancelStep") == ERROR
    # a directional derivative of something that is not an output of Co-Simulation
    unknown, known = (ctypes.c_uint * 1)(raw.vr["x"]), (ctypes.c_uint * 1)(raw.vr["V_B"])
    seed, sens = (ctypes.c_double * 1)(1.0), (ctypes.c_double * 1)()
    assert raw.call("fmi2GetDirectionalDerivative", unknown, ctypes.c_size_t(1), known, ctypes.c_size_t(1), seed, sens) == ERROR
    msgs = raw.messages(ERROR)
    # fmi2CancelStep belongs to stepInProgress (FMI 2.0.4, 4.2.4), where this FMU never is
    assert any("Co-Simulation only" in m for m in msgs)
    assert any("fmi2CancelStep is not allowed in mode 'step complete'" in m for m in msgs)
    assert raw.step(0.0, 0.1) == OK  # and the instance is unharmed


def test_wrong_guid_or_type_gives_no_instance(fmu_path):
    f = RawFMU(fmu_path, instantiate=False)
    assert not f.instantiate(guid="{00000000-0000-0000-0000-000000000000}")
    assert any("does not match" in m for m in f.messages())
    assert not f.instantiate(kind=2)
    assert any("Co-Simulation" in m for m in f.messages())


def test_quiet_unless_asked(fmu_path):
    quiet = RawFMU(fmu_path, logging_on=False)
    try:
        assert quiet.init(inputs={"x": 0.025}) == OK
        run_steps(quiet, 0.0, 20, 0.05, 0.025, v=1e-4, V=1000.0)
        assert quiet.log == []
    finally:
        quiet.free()
    chatty = RawFMU(fmu_path, logging_on=True)
    try:
        assert chatty.init(inputs={"x": 0.025}) == OK
        run_steps(chatty, 0.0, 3, 0.05, 0.025, v=1e-4, V=1000.0)
        assert any(c == "logEvents" for _, c, _ in chatty.log)
    finally:
        chatty.free()


def test_breakdown_and_lost_tension_warn_once_per_crossing(fmu_path):
    f = RawFMU(fmu_path)
    try:
        assert f.init(params={"film.E_breakdown": 8e7, "frame.enabled": False}, inputs={"x": 0.02}) == OK
        t = 0.0
        for V in (10000.0, 10000.0, 10000.0, 0.0, 0.0, 10000.0, 10000.0):
            f.set_real({"V_B": V, "x": 0.02})
            assert f.step(t, 0.01) in (OK, WARNING)
            t += 0.01
        breakdown = [m for s, c, m in f.log if c == "logStatusWarning" and "E_breakdown" in m]
        assert len(breakdown) == 2, f.log  # two crossings, two warnings
        tension = [m for s, c, m in f.log if c == "logStatusWarning" and "lost tension" in m]
        assert len(tension) == 2, f.log  # 10 kV at 20 mm: F_em outweighs the relaxed film, twice
    finally:
        f.free()
