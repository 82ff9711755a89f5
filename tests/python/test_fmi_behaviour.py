"""The behaviour of the FMI calls, on every interface: FMI 2.0 and 3.0, each in
Co-Simulation and Model Exchange (a Model Exchange "step" is the
integration of the FMU's own derivatives, as an importing tool does it).
Bad values are refused with their name and range, calls in the wrong state
or of the other interface are refused with a message and change nothing,
states round-trip bit for bit, instances are independent, random call
sequences agree with a twin instance, and no output is ever NaN behind an
OK status."""

from __future__ import annotations

import ctypes
import math
import multiprocessing as mp
import threading
from typing import Any, Callable

import pytest
from hypothesis import HealthCheck, settings

from hypothesis_profiles import examples
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, precondition, rule

import model_reference as ref
from deasim.runtime.resources import default_fmu_path
from fmi_driver import DISCARD, Driver, ERROR, INTERFACES, OK, RawFMU, WARNING

FMU = default_fmu_path()
OUTPUTS = ["F_a", "F_f", "F_ve", "F_em", "F_s", "q", "V_DE", "i_B", "C_DE", "lambda", "E_field", "P_B", "W_es"]


@pytest.fixture(params=INTERFACES)
def interface(request) -> str:
    return request.param


@pytest.fixture
def drv(interface):
    d = Driver(FMU, interface)
    yield d
    d.free()


def finite_outputs(d: Driver) -> bool:
    st_, vals = d.get_reals(OUTPUTS)
    return st_ <= WARNING and all(math.isfinite(v) for v in vals)


# -- values -------------------------------------------------------------------------------

BAD_PARAMETERS = [
    ("film.x_ref", 0.0, "film.x_ref = 0 is out of range: allowed range is (0, inf)"),
    ("film.lambda_p", 0.5, "film.lambda_p = 0.5 is out of range: allowed range is [1, inf)"),
    ("elec.R_L", -1.0, "elec.R_L = -1 is out of range: allowed range is (0, inf)"),
    ("prony.c2", 1.01, "prony.c2 = 1.01 is out of range: allowed range is [0, 1]"),
    ("frame.K3", math.nan, "frame.K3 = nan is out of range: allowed range is [0, inf)"),
    ("ogden.alpha2", math.inf, "ogden.alpha2 = inf is out of range: allowed range is a finite number"),
    ("solver.h_max", -1.0, "solver.h_max = -1 is out of range: allowed range is 0 (no limit) or [2^-40 = 9.094947e-13, inf) s"),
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
]


@pytest.mark.parametrize("name,value,fragment", BAD_PARAMETERS, ids=[f"{b[0]}={b[1]}" for b in BAD_PARAMETERS])
def test_a_parameter_out_of_range_is_refused_with_its_name_value_and_range(drv, name, value, fragment):
    assert drv.setup() == OK
    assert drv.set_real({name: value}) == ERROR
    assert any(fragment in m for m in drv.messages(ERROR)), drv.messages()
    # read back in Initialization Mode (no fmi2GetReal in instantiated, FMI 2.0.4's tables)
    assert drv.enter_init() == OK
    assert drv.get(name) == float(drv.var[name].start)
    assert drv.exit_init() == OK


@pytest.mark.parametrize("params,inputs,fragment", [
    ({"prony.c1": 0.6, "prony.c2": 0.5}, {}, "prony.c1 + prony.c2 = 1.1"),
    ({"frame.r_s0": 0.5}, {}, "frame.r_s0 = 0.5 m is out of range"),
    ({}, {"x": 0.2}, "input x = 0.2 m is out of range"),
    ({"ogden.alpha1": 1e9}, {}, "ogden.alpha1 = 1e+09 is out of range: allowed range is [0, "),
    ({"frame.r_s0": 0.2}, {}, "frame.r_s0 = 0.2 m is out of range"),
    ({"ogden.mu1": -1e5}, {}, "ogden.mu1 * ogden.alpha1"),
    ({"frame.enabled": False}, {"x": -0.01}, "input x = -0.01 m is out of range: allowed range is (0, inf)"),
])
def test_an_inconsistent_set_is_refused_at_initialisation_and_can_be_fixed(drv, params, inputs, fragment):
    assert drv.init(params=params, inputs=inputs) == ERROR
    assert any(fragment in m for m in drv.messages(ERROR)), drv.messages()
    # fixable without a new instance
    assert drv.set_real({"x": 0.02}) == OK
    for k in params:
        assert drv.set_any({k: ref.PARAMS[k]}) == OK
    assert drv.exit_init() == OK


def test_a_fixed_parameter_cannot_change_after_initialisation(drv):
    assert drv.init(inputs={"x": 0.02}) == OK
    assert drv.set_real({"elec.R_E": 2e5}) == ERROR
    assert any("elec.R_E has variability fixed" in m for m in drv.messages(ERROR))
    assert drv.get("elec.R_E") == ref.p("elec.R_E")


def test_inputs_leaving_the_domain_are_refused_in_a_step_and_the_instance_goes_on(drv):
    assert drv.init(inputs={"x": 0.02}) == OK
    drv.set_real({"x": 0.02})
    assert drv.step(0.0, 0.05) == OK
    saved = drv.get_state()
    drv.set_real({"x": 0.2})
    assert drv.step(0.05, 0.05) == DISCARD
    assert any("input x = 0.2 m is out of range" in m for m in drv.messages(DISCARD)), drv.messages()
    assert drv.real_status() == (OK, pytest.approx(0.05))
    assert drv.recover(saved) == OK
    drv.free_state(saved)
    drv.set_real({"x": 0.021})
    assert drv.step(0.05, 0.05) == OK and finite_outputs(drv)


@pytest.mark.parametrize("name,value", [("V_B", math.nan), ("x", math.nan), ("V_B", math.inf)])
def test_a_non_finite_input_warns_when_set_and_is_refused_by_the_step(drv, name, value):
    """Never a silent NaN: the outputs keep their values, the step refuses it."""
    assert drv.init(inputs={"x": 0.02}) == OK
    good = drv.get_real(["F_a", "i_B"])
    assert drv.set_real({name: value}) == WARNING
    assert drv.get_reals(["F_a", "i_B"])[1] == good
    assert drv.step(0.0, 0.01) == DISCARD
    assert any(f"input {name} = {value}" in m for m in drv.messages())


def test_references_arrays_and_types(drv):
    assert drv.init(inputs={"x": 0.02}) == OK
    n = (ctypes.c_size_t(1),) if drv.v3 else ()
    vals = (ctypes.c_double * 1)()
    assert drv.call("fmi2GetReal", (ctypes.c_uint * 1)(99999), ctypes.c_size_t(1), vals, *n) == ERROR
    assert any("unknown value reference 99999" in m for m in drv.messages(ERROR))
    assert drv.call("fmi2GetReal", None, ctypes.c_size_t(1), vals, *n) == ERROR
    assert drv.call("fmi2GetReal", None, ctypes.c_size_t(0), None, *((ctypes.c_size_t(0),) if drv.v3 else ())) == OK
    assert drv.call("fmi2SetReal", None, ctypes.c_size_t(0), None, *((ctypes.c_size_t(0),) if drv.v3 else ())) == OK
    assert drv.call("fmi2GetReal", (ctypes.c_uint * 1)(drv.vr["frame.enabled"]), ctypes.c_size_t(1), vals, *n) == ERROR
    assert any("is a Boolean, not a Real" in m for m in drv.messages(ERROR))
    assert drv.set_real({"F_a": 1.0}) == ERROR and any("F_a is an output" in m for m in drv.messages(ERROR))
    assert drv.set_real({"state.q": 1.0}) == ERROR
    name = "fmi3GetString" if drv.v3 else "fmi2GetString"
    strings = (ctypes.c_char_p * 1)()
    assert drv.fn(name)(ctypes.c_void_p(drv.c), (ctypes.c_uint * 1)(1), ctypes.c_size_t(1), strings, *n) == ERROR
    assert any("no String variables" in m for m in drv.messages(ERROR))
    if drv.v3:  # the independent variable
        assert drv.get_reals(["V_B"])[0] == OK
        t = (ctypes.c_double * 1)()
        assert drv.call("fmi3GetFloat64", (ctypes.c_uint * 1)(0), ctypes.c_size_t(1), t, ctypes.c_size_t(1)) == OK


def test_functions_of_the_other_interface_and_calls_in_the_wrong_state_are_refused(drv):
    assert drv.setup() == OK
    assert drv.step(0.0, 0.1) in (ERROR, DISCARD)  # before initialisation
    assert any("is not allowed" in m for m in drv.messages(ERROR))
    assert drv.enter_init() == OK and drv.exit_init() == OK
    if drv.me:
        do_step = "fmi3DoStep" if drv.v3 else "fmi2DoStep"
        args = ((ctypes.c_double(0.0), ctypes.c_double(0.1), ctypes.c_bool(True)) + tuple(
            ctypes.byref(x) for x in (ctypes.c_bool(), ctypes.c_bool(), ctypes.c_bool(), ctypes.c_double()))
            if drv.v3 else (ctypes.c_double(0.0), ctypes.c_double(0.1), ctypes.c_int(1)))
        assert drv.fn(do_step)(ctypes.c_void_p(drv.c), *args) == ERROR
        assert any("belongs to Co-Simulation" in m for m in drv.messages(ERROR))
    else:
        assert drv.call("fmi2EnterEventMode") == ERROR
        assert drv.call("fmi2SetTime", ctypes.c_double(1.0)) == ERROR
        assert any("belongs to Model Exchange" in m for m in drv.messages(ERROR))
    assert drv.call("fmi2EnterInitializationMode", *((ctypes.c_bool(False), ctypes.c_double(0), ctypes.c_double(0),
                                                     ctypes.c_bool(False), ctypes.c_double(0)) if drv.v3 else ())) == ERROR
    assert drv.step(0.0, 0.05) in (OK, WARNING) and finite_outputs(drv)  # and the instance is unharmed


def test_a_wrong_token_gives_no_instance(interface):
    d = Driver(FMU, interface, instantiate=False)
    assert not d.instantiate(token="{00000000-0000-0000-0000-000000000000}")
    assert any("does not match" in m for m in d.messages())
    if not d.v3:  # an fmi2Type that is neither fmi2ModelExchange nor fmi2CoSimulation
        assert not d.instantiate(kind=2)
        assert any("Co-Simulation" in m for m in d.messages())


def test_quiet_unless_asked(interface):
    for on in (False, True):
        d = Driver(FMU, interface, logging_on=on)
        try:
            if on and not d.me:
                # Co-Simulation's routine restarts (one per step whose inputs
                # jump) have their own category, off unless it is named
                cats = (ctypes.c_char_p * 1)(b"logSolverRestarts")
                assert d.call("fmi2SetDebugLogging", (ctypes.c_bool if d.v3 else ctypes.c_int)(1),
                              ctypes.c_size_t(1), cats) == OK
            assert d.init(inputs={"x": 0.025}) == OK
            t = 0.0
            for k in range(4):
                d.set_real({"x": 0.025 + 1e-4 * t, "v": 1e-4, "V_B": 1000.0 * (k > 0)})
                assert d.step(t, 0.05) in (OK, WARNING)
                t += 0.05
            if d.me:
                # what fmpy's CVODE does: it evaluates past the communication
                # point, then the inputs jump there: the FMU asks for a step
                # event (logEvents), which it logs only when asked to
                _, x = d.continuous_states()
                d.derivatives_at(t + 0.01, x)
                d.set_time(t)
                d.set_real({"V_B": 2000.0})
                assert d.completed_integrator_step() == (OK, True)
            assert (d.log == []) != on, d.log
        finally:
            d.free()


# -- states, reset, instances --------------------------------------------------------------


def run(d: Driver, t0: float, n: int, h: float, V: float = 4000.0) -> list[list[float]]:
    rows, t = [], t0
    for _ in range(n):
        assert d.set_real({"x": 0.015 + 1e-3 * t, "v": 1e-3, "a": 0.0, "V_B": V}) == OK
        assert d.step(t, h) in (OK, WARNING), d.messages()[-2:]
        t += h
        rows.append(d.get_real(["F_a", "F_f", "q", "i_B", "E_B", "W_em"]))
    return rows


def test_a_restored_state_continues_bit_for_bit_also_in_a_fresh_instance(drv, interface):
    assert drv.init(inputs={"x": 0.015}) == OK
    run(drv, 0.0, 6, 0.05)
    s = drv.get_state()
    t_saved = drv.time
    first = run(drv, 0.3, 6, 0.05)
    assert drv.set_state(s) == OK
    drv.time = t_saved
    assert run(drv, 0.3, 6, 0.05) == first
    blob = drv.serialize(s)
    other = Driver(FMU, interface, name="other")
    try:
        st_, s2 = other.deserialize(blob)
        assert st_ == OK and other.set_state(s2) == OK
        other.time = t_saved
        assert run(other, 0.3, 6, 0.05) == first
        damaged = bytearray(blob)
        damaged[-16] ^= 0x10
        assert other.deserialize(bytes(damaged))[0] == ERROR
        assert other.deserialize(blob[:40])[0] == ERROR
        assert other.free_state(s2) == OK
    finally:
        other.free()
    assert drv.free_state(s) == OK and not s.value


def test_reset_then_the_same_run_gives_identical_results(drv):
    def once() -> list[list[float]]:
        assert drv.init(inputs={"x": 0.015}) == OK
        return run(drv, 0.0, 5, 0.05)

    first = once()
    assert drv.reset() == OK
    assert once() == first


def solo(interface: str, V: float, n: int, h: float) -> list[list[float]]:
    d = Driver(FMU, interface, name=f"solo{V}")
    try:
        assert d.init(inputs={"x": 0.015}) == OK
        return run(d, 0.0, n, h, V)
    finally:
        d.free()


def test_instances_in_lockstep_and_in_threads_give_their_solo_results(interface):
    """No state is shared: two instances stepped alternately, and two in two
    threads at once, give what each gives alone (Co-Simulation: 400 steps in
    lockstep and 3,000 in the threads; Model Exchange, whose steps the tests'
    driver integrates in Python, 40)."""
    me = interface.endswith("me")
    n_lockstep, n_threads, h = (40, 40, 0.01) if me else (400, 3000, 0.01)
    expected = {V: solo(interface, V, n_lockstep, h) for V in (4000.0, 1500.0)}
    a, b = Driver(FMU, interface, name="a"), Driver(FMU, interface, name="b")
    try:
        assert a.init(inputs={"x": 0.015}) == OK and b.init(inputs={"x": 0.015}) == OK
        ra, rb, t = [], [], 0.0
        for _ in range(n_lockstep):
            ra += run(a, t, 1, h, 4000.0)
            rb += run(b, t, 1, h, 1500.0)
            t += h
    finally:
        a.free()
        b.free()
    assert ra == expected[4000.0] and rb == expected[1500.0]
    assert ra != rb
    expected = {V: solo(interface, V, n_threads, h) for V in (4000.0, 1500.0)}
    got: dict[float, Any] = {}
    threads = [threading.Thread(target=lambda V=V: got.__setitem__(V, solo(interface, V, n_threads, h)))
               for V in expected]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert got == expected


# -- FMI 2.0 Co-Simulation: the outputs at the inputs, the initial state, stepFailed, step
# arguments, blobs, functions it does not provide, warnings (RawFMU) ----------------------------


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


# -- a table of bad calls, each in a child process -------------------------------------------


def _child(interface: str, action: Callable[[Driver], int], queue: Any) -> None:
    d = Driver(FMU, interface)
    assert d.init(inputs={"x": 0.02}) == OK
    status = action(d)
    queue.put((status, d.messages(), finite_outputs(d)))
    d.free()


CHILD_CASES: dict[str, tuple[Callable[[Driver], int], tuple[int, ...]]] = {
    "zero step": (lambda d: d.step(0.0, 0.0), (ERROR, DISCARD)),
    "NaN step": (lambda d: d.step(0.0, math.nan), (ERROR, DISCARD)),
    "huge voltage": (lambda d: (d.set_real({"V_B": 1e300}), d.step(0.0, 0.01))[1], (DISCARD,)),
    "acceleration that leaves the reach": (lambda d: (d.set_real({"a": 1e6}), d.step(0.0, 0.01))[1], (DISCARD,)),
    "NULL state to set": (lambda d: d.call("fmi2SetFMUstate", None), (ERROR,)),
    "garbage blob": (lambda d: d.deserialize(b"garbage" * 99)[0], (ERROR,)),
}


@pytest.mark.parametrize("case", list(CHILD_CASES))
def test_bad_call_in_a_child_process(interface, case):
    action, statuses = CHILD_CASES[case]
    if case.endswith("step") and interface.endswith("me"):
        pytest.skip("the step size is a Co-Simulation argument; a Model Exchange tool chooses its own")
    ctx = mp.get_context("fork")
    q = ctx.Queue()
    p = ctx.Process(target=_child, args=(interface, action, q))
    p.start()
    p.join(60)
    assert p.exitcode == 0, f"the host process died (exit code {p.exitcode})"
    status, messages, finite = q.get(timeout=5)
    assert status in statuses and messages and finite, (status, messages)


# -- random call sequences against a twin ------------------------------------------------------

INPUT_X = st.one_of(st.floats(0.012, 0.05), st.sampled_from([0.0, -0.01, 0.2, math.nan, math.inf]))
VOLTS = st.one_of(st.floats(0.0, 5000.0), st.sampled_from([math.nan, -math.inf, 1e9, 1e300]))
PARAMS = st.sampled_from([("elec.R_E", 2e5), ("elec.R_E", -1.0), ("prony.c1", 0.5), ("prony.c1", 2.0),
                          ("film.lambda_p", 0.5), ("frame.K1", 0.02), ("g", math.nan), ("film.x_ref", 0.006)])
TOLERANCES = st.sampled_from([1e-8, 1e-6, 2.0, -1.0])  # the last two out of [1e-14, 0.1]


class Calls(RuleBasedStateMachine):
    """Any call in any order on `fmu`, with any values (tolerances, parameters
    and inputs outside their ranges, not finite; in Co-Simulation steps of
    any size from any time); `twin` receives only what `fmu` accepted.  A
    refused call changes nothing and says why, so both agree bit for bit
    after every call; nothing crashes and no output is NaN behind OK.
    (Which call is allowed in which state is test_call_table.py's, from
    the standards' tables, exhaustively.)"""

    interface = "fmi2-cs"  # each interface's machine sets its own (machine_for)

    @initialize()
    def start(self) -> None:
        self.fmu = Driver(FMU, self.interface, name="fmu")
        self.twin = Driver(FMU, self.interface, name="twin")
        self.mode = "instantiated"
        self.saved: list = []

    def both(self, fn: Callable[[Driver], int]) -> int:
        n = len(self.fmu.log)
        s = fn(self.fmu)
        if s == ERROR:
            assert len(self.fmu.log) > n, "an error without a message"
        else:
            assert fn(self.twin) == s
        return s

    def teardown(self) -> None:
        for a, b, *_ in self.saved:
            self.fmu.free_state(a)
            self.twin.free_state(b)
        self.fmu.free()
        self.twin.free()

    @rule(tol=TOLERANCES)
    def enter_init(self, tol) -> None:
        def setup_and_enter(d: Driver) -> int:
            s = d.setup(tol)  # FMI 3 only keeps it for fmi3EnterInitializationMode
            return s if s != OK else d.enter_init()

        s = self.both(setup_and_enter)
        if self.mode != "instantiated" or not 1e-14 <= tol <= 0.1:
            assert s == ERROR
        elif s == OK:
            self.mode = "init"

    @rule()
    def exit_init(self) -> None:
        s = self.both(lambda d: d.exit_init())
        if self.mode != "init":
            assert s == ERROR
        elif s in (OK, WARNING):
            self.mode = "running"

    @rule(p=PARAMS)
    def set_param(self, p) -> None:
        s = self.both(lambda d: d.set_real({p[0]: p[1]}))
        if self.mode == "running":
            assert s == ERROR

    @rule(x=INPUT_X, V=VOLTS, v=st.floats(-0.01, 0.01), a=st.floats(-0.1, 0.1))
    def set_inputs(self, x, V, v, a) -> None:
        self.both(lambda d: d.set_real({"x": x, "V_B": V, "v": v, "a": a}))

    @precondition(lambda self: self.mode == "running")
    @rule(h=st.sampled_from([0.01, 0.05, 0.2]))
    def step(self, h) -> None:
        t = self.fmu.time if self.fmu.me else self.fmu.real_status()[1]
        s = self.both(lambda d: d.step(t, h))
        if s in (OK, WARNING) and not self.fmu.me:
            self.fmu.time = self.twin.time = t + h

    @precondition(lambda self: self.interface.endswith("cs"))
    @rule(h=st.one_of(st.floats(1e-4, 0.5), st.sampled_from([0.0, -0.1, math.nan])),
          skew=st.sampled_from([0.0, 0.0, 0.3]))
    def step_with_any_arguments(self, h, skew) -> None:
        """Co-Simulation: a step of any size, from the FMU's time or not, in
        any mode; refused unless running, h > 0 and from its time."""
        t = self.fmu.real_status()[1] if self.mode == "running" else 0.0
        s = self.both(lambda d: d.step(t + skew, h))
        if self.mode != "running" or not h > 0 or skew != 0.0:
            assert s == ERROR
        elif s in (OK, WARNING):
            self.fmu.time = self.twin.time = t + h

    @precondition(lambda self: len(self.saved) < 3)
    @rule()
    def get_state(self) -> None:
        self.saved.append((self.fmu.get_state(), self.twin.get_state(), self.mode, self.fmu.time,
                           self.fmu.last_successful))

    @precondition(lambda self: self.saved)
    @rule(data=st.data())
    def set_state(self, data) -> None:
        a, b, mode, t, last = data.draw(st.sampled_from(self.saved))
        blob = self.fmu.serialize(a)
        s, c = self.fmu.deserialize(blob)
        assert s == OK and self.fmu.set_state(c) == OK and self.twin.set_state(b) == OK
        self.fmu.free_state(c)
        self.mode = mode
        for d in (self.fmu, self.twin):
            d.time, d.last_successful = t, last
            if d.v3 and not d.me:
                d.last_successful = last

    @rule()
    def reset(self) -> None:
        assert self.both(lambda d: d.reset()) == OK
        self.mode = "instantiated"

    @rule()
    def terminate(self) -> None:
        s = self.both(lambda d: d.terminate())
        if s == OK:
            self.mode = "terminated"

    @invariant()
    def same_and_finite(self) -> None:
        if not hasattr(self, "fmu") or self.mode == "instantiated":
            return
        sa, a = self.fmu.get_reals(OUTPUTS)
        sb, b = self.twin.get_reals(OUTPUTS)
        assert sa == sb and a == b
        if sa == OK:
            assert all(math.isfinite(v) for v in a)



def machine_for(interface: str) -> type:
    """The state machine of one interface."""
    return type(f"Calls_{interface.replace('-', '_')}", (Calls,), {"interface": interface})


@pytest.mark.parametrize("iface", INTERFACES)
def test_random_call_sequences_agree_with_a_twin(iface):
    machine = machine_for(iface)
    # FMI 2 Co-Simulation at the 150 examples of 30 calls of the FMI 2 machine it absorbed
    n, calls = {"fmi2-cs": (150, 30), "fmi3-cs": (60, 20)}.get(iface, (25, 20))
    machine.TestCase.settings = settings(max_examples=examples(n), stateful_step_count=calls,
                                         suppress_health_check=[HealthCheck.too_slow])
    machine.TestCase("runTest").runTest()


@pytest.mark.parametrize("iface", INTERFACES)
def test_the_sequence_that_once_failed_a_fresh_clone(iface):
    """Kept as an explicit example: start, enter_init, exit_init, step(0.01),
    enter_init (refused), step(0.01).  The refused fmi2SetupExperiment inside
    enter_init moved the tests' driver's clock back to 0 (not the FMU's), so
    the next Model Exchange step ran from the wrong time: the driver now
    moves its clock only when the FMU takes the call."""
    m = machine_for(iface)()
    m.start()
    try:
        for call in (lambda: m.enter_init(1e-8), m.exit_init, lambda: m.step(h=0.01), lambda: m.enter_init(1e-8),
                     lambda: m.step(h=0.01)):
            m.same_and_finite()
            call()
        m.same_and_finite()
    finally:
        m.teardown()
