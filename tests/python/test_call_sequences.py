"""Random sequences of FMI calls, legal and illegal.

A hypothesis state machine drives one instance (`fmu`) with any call in any
order.  A second instance (`twin`) receives only the calls that `fmu`
accepted.  Illegal calls must return fmi2Error with a message and change
nothing, so the two must agree bit for bit after every call; nothing may
crash, and no output may ever be NaN."""

from __future__ import annotations

import math

from hypothesis import HealthCheck, settings
from hypothesis_profiles import examples
from hypothesis import strategies as st
from hypothesis.stateful import RuleBasedStateMachine, initialize, invariant, precondition, rule

from deasim.runtime.resources import default_fmu_path
from fmi_driver import DISCARD, ERROR, OK, WARNING, RawFMU

OUTPUTS = ["F_a", "F_f", "F_ve", "F_em", "F_s", "q", "V_DE", "i_B", "C_DE", "E_field", "E_B", "W_em"]
INPUT_VALUES = st.one_of(st.floats(0.012, 0.05), st.sampled_from([0.0, -0.01, 0.2, math.nan, math.inf]))
VOLTS = st.one_of(st.floats(0.0, 5000.0), st.sampled_from([math.nan, -math.inf, 1e9]))
PARAMS = st.sampled_from([("elec.R_E", 2e5), ("elec.R_E", -1.0), ("prony.c1", 0.5), ("prony.c1", 2.0),
                          ("film.lambda_p", 0.5), ("frame.K1", 0.02), ("g", math.nan), ("film.x_ref", 0.006)])

MODES_ALLOWED = {"fmi2SetupExperiment": {"instantiated"}, "fmi2EnterInitializationMode": {"instantiated"},
                 "fmi2ExitInitializationMode": {"init"}, "fmi2DoStep": {"running", "failed"},
                 "fmi2Terminate": {"init", "running", "failed"}}


class FMICalls(RuleBasedStateMachine):
    @initialize()
    def start(self) -> None:
        self.fmu = RawFMU(default_fmu_path(), name="fmu")
        self.twin = RawFMU(default_fmu_path(), name="twin")
        self.mode = "instantiated"
        self.time = 0.0
        self.states: list = []

    def both(self, fn, expect_legal: bool | None = None) -> int:
        n = len(self.fmu.log)
        status = fn(self.fmu)
        if status == ERROR:
            assert len(self.fmu.log) > n, "fmi2Error without a log message"
        else:
            twin_status = fn(self.twin)
            assert twin_status == status, (status, twin_status)
        if expect_legal is False:
            assert status == ERROR
        return status

    def teardown(self) -> None:
        for s in self.states:
            self.fmu.free_state(s[0])
            self.twin.free_state(s[1])
        self.fmu.free()
        self.twin.free()

    @rule(tol=st.sampled_from([1e-6, 1e-8, 2.0, -1.0]))
    def setup(self, tol: float) -> None:
        legal = self.mode in MODES_ALLOWED["fmi2SetupExperiment"] and 1e-14 <= tol <= 0.1
        st_ = self.both(lambda f: f.setup(tol, 0.0, 1000.0), expect_legal=None if legal else False)
        assert (st_ == OK) == legal

    @rule()
    def enter_init(self) -> None:
        legal = self.mode in MODES_ALLOWED["fmi2EnterInitializationMode"]
        st_ = self.both(lambda f: f.call("fmi2EnterInitializationMode"), None if legal else False)
        if st_ == OK:
            self.mode = "init"

    @rule()
    def exit_init(self) -> None:
        st_ = self.both(lambda f: f.call("fmi2ExitInitializationMode"),
                        None if self.mode in MODES_ALLOWED["fmi2ExitInitializationMode"] else False)
        if st_ in (OK, WARNING):
            self.mode = "running"
            self.time = 0.0

    @rule(p=PARAMS)
    def set_param(self, p) -> None:
        name, value = p
        st_ = self.both(lambda f: f.set_real({name: value}))
        if self.mode not in ("instantiated", "init"):
            assert st_ == ERROR  # fixed after initialisation

    @rule(x=INPUT_VALUES, V=VOLTS, v=st.floats(-0.01, 0.01), a=st.floats(-0.1, 0.1))
    def set_inputs(self, x, V, v, a) -> None:
        self.both(lambda f: f.set_real({"x": x, "V_B": V, "v": v, "a": a}))

    @rule(h=st.one_of(st.floats(1e-4, 0.5), st.sampled_from([0.0, -0.1, math.nan])), skew=st.sampled_from([0.0, 0.0, 0.3]))
    def do_step(self, h, skew) -> None:
        legal = self.mode in MODES_ALLOWED["fmi2DoStep"] and h > 0 and skew == 0.0
        st_ = self.both(lambda f: f.step(self.time + skew, h), None if legal else False)
        if st_ in (OK, WARNING):
            self.time += h
            self.mode = "running"
        elif st_ == DISCARD:
            self.mode = "failed"

    @precondition(lambda self: len(self.states) < 4)
    @rule()
    def get_state(self) -> None:
        s1, s2 = self.fmu.get_state(), self.twin.get_state()
        self.states.append((s1, s2, self.mode, self.time))

    @precondition(lambda self: self.states)
    @rule(data=st.data())
    def set_state(self, data) -> None:
        s1, s2, mode, time = data.draw(st.sampled_from(self.states))
        assert self.fmu.set_state(s1) == OK and self.twin.set_state(s2) == OK
        self.mode, self.time = mode, time

    @precondition(lambda self: self.states)
    @rule(data=st.data())
    def serialize_round_trip(self, data) -> None:
        s1, s2, mode, time = data.draw(st.sampled_from(self.states))
        blob = self.fmu.serialize(s1)
        st_, s = self.fmu.deserialize(blob)
        assert st_ == OK and self.fmu.set_state(s) == OK and self.twin.set_state(s2) == OK
        self.fmu.free_state(s)
        self.mode, self.time = mode, time

    @rule()
    def reset(self) -> None:
        assert self.both(lambda f: f.call("fmi2Reset")) == OK
        self.mode, self.time = "instantiated", 0.0

    @rule()
    def terminate(self) -> None:
        st_ = self.both(lambda f: f.call("fmi2Terminate"), None if self.mode in MODES_ALLOWED["fmi2Terminate"] else False)
        if st_ == OK:
            self.mode = "terminated"

    @rule(name=st.sampled_from(["fmi2EnterEventMode", "fmi2EnterContinuousTimeMode", "fmi2CancelStep"]))
    def not_provided(self, name) -> None:
        self.both(lambda f: f.call(name), expect_legal=False)

    @invariant()
    def same_outputs_and_never_nan(self) -> None:
        if not hasattr(self, "fmu") or self.mode == "instantiated":
            return
        a = self.fmu.get_real(OUTPUTS)
        b = self.twin.get_real(OUTPUTS)
        assert a == b or all(x == y or (math.isnan(x) and math.isnan(y)) for x, y in zip(a, b))
        assert all(math.isfinite(x) for x in a), dict(zip(OUTPUTS, a))


# CI replays a fixed set of sequences (a landing must not depend on luck);
# the profile (hypothesis_profiles.py) fixes the search in CI; DEASIM_HYPOTHESIS_EXPLORE=1 explores
FMICalls.TestCase.settings = settings(max_examples=examples(150), stateful_step_count=30,
                                      suppress_health_check=[HealthCheck.too_slow])
test_fmi_call_sequences = FMICalls.TestCase
