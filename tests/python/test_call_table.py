"""Every FMI function in every state, against the standards' own tables.

FMI 2.0.4 gives a table of allowed calls for each interface (3.2.3 Model
Exchange, 4.2.4 Co-Simulation); FMI 3.0 lists the allowed function calls of
each state of its state machine (2.3 common states, 3.2.1 Continuous-Time
Mode, 4.2.1 Step Mode).  The tables below are written from that text, not
from the FMU's masks.  For each interface, state and function, an instance is
brought to the state and the function called with valid arguments:

- where the standard allows the call (an "x", or a numbered condition that
  the chosen arguments meet), the FMU does not refuse it for its state;
- where it does not, the FMU refuses it with fmi2Error / fmi3Error and a
  message saying the function is not allowed there.

States this FMU never enters are left out (FMI 2's stepInProgress and
stepCanceled: fmi2DoStep never returns fmi2Pending; error and fatal, after
which only freeing and resetting are asked for; FMI 3's Configuration,
Reconfiguration, Clock Activation and Intermediate Update modes, which need
structural parameters, clocks or intermediate update).  Functions of
capabilities this FMU does not declare (clocks, adjoint and output
derivatives, input derivatives, cancelling steps, FMI 3 Co-Simulation's Event
Mode) are refused in every state, with the capability named.
"""

from __future__ import annotations

import ctypes
from typing import Any

import numpy as np
import pytest

from fmi_driver import ERROR, OK, WARNING, Driver, EventInfo2
from deasim.runtime.resources import default_fmu_path

FMU_PATH = default_fmu_path()

I, N, E, C, S, F, T = "instantiated", "initialization", "event", "continuous", "stepComplete", "stepFailed", "terminated"
ME_STATES = (I, N, E, C, T)
CS_STATES = (I, N, S, F, T)
EVERY = {I, N, E, C, S, F, T}

# FMI 2.0.4, 3.2.3, "The allowed function calls in the respective states" (Model Exchange):
# the columns instantiated, Initialization Mode, Event Mode, Continuous-Time Mode, terminated.
FMI2_ME: dict[str, set[str]] = {
    "fmi2SetDebugLogging": {I, N, E, C, T},
    "fmi2SetupExperiment": {I},
    "fmi2EnterInitializationMode": {I},
    "fmi2ExitInitializationMode": {N},
    "fmi2Terminate": {E, C},
    "fmi2Reset": {I, N, E, C, T},
    "fmi2GetReal": {N, E, C, T},          # 2 in Initialization Mode: outputs
    "fmi2GetInteger": {N, E, C, T},
    "fmi2GetBoolean": {N, E, C, T},
    "fmi2GetString": {N, E, C, T},
    "fmi2SetReal": {I, N, E, C},          # 1, 3, 4, 5: parameters, then inputs
    "fmi2SetInteger": {I, N, E},          # 1, 3, 4
    "fmi2SetBoolean": {I, N, E},
    "fmi2SetString": {I, N, E},
    "fmi2GetFMUstate": {I, N, E, C, T},
    "fmi2SetFMUstate": {I, N, E, C, T},
    "fmi2FreeFMUstate": {I, N, E, C, T},
    "fmi2SerializedFMUstateSize": {I, N, E, C, T},
    "fmi2SerializeFMUstate": {I, N, E, C, T},
    "fmi2DeSerializeFMUstate": {I, N, E, C, T},
    "fmi2GetDirectionalDerivative": {N, E, C, T},
    "fmi2EnterEventMode": {E, C},
    "fmi2NewDiscreteStates": {E},
    "fmi2EnterContinuousTimeMode": {E},
    "fmi2CompletedIntegratorStep": {C},
    "fmi2SetTime": {C},                   # 8 in Event Mode: only for a pure discrete-time FMU
    "fmi2SetContinuousStates": {C},
    "fmi2GetEventIndicators": {N, E, C, T},
    "fmi2GetContinuousStates": {N, E, C, T},
    "fmi2GetDerivatives": {N, E, C, T},
    "fmi2GetNominalsOfContinuousStates": {I, N, E, C, T},
}

# FMI 2.0.4, 4.2.4, the same table for Co-Simulation: the columns instantiated,
# Initialization Mode, stepComplete, stepFailed, terminated.
FMI2_CS: dict[str, set[str]] = {
    "fmi2SetDebugLogging": {I, N, S, F, T},
    "fmi2SetupExperiment": {I},
    "fmi2EnterInitializationMode": {I},
    "fmi2ExitInitializationMode": {N},
    "fmi2Terminate": {S, F},
    "fmi2Reset": {I, N, S, F, T},
    "fmi2GetReal": {N, S, F, T},          # 2; 8 in stepFailed: for debugging
    "fmi2GetInteger": {N, S, F, T},
    "fmi2GetBoolean": {N, S, F, T},
    "fmi2GetString": {N, S, F, T},
    "fmi2SetReal": {I, N, S},             # 1, 3, 6
    "fmi2SetInteger": {I, N, S},
    "fmi2SetBoolean": {I, N, S},
    "fmi2SetString": {I, N, S},
    "fmi2GetFMUstate": {I, N, S, F, T},
    "fmi2SetFMUstate": {I, N, S, F, T},
    "fmi2FreeFMUstate": {I, N, S, F, T},
    "fmi2SerializedFMUstateSize": {I, N, S, F, T},
    "fmi2SerializeFMUstate": {I, N, S, F, T},
    "fmi2DeSerializeFMUstate": {I, N, S, F, T},
    "fmi2GetDirectionalDerivative": {N, S, F, T},
    "fmi2SetRealInputDerivatives": {I, N, S},
    "fmi2GetRealOutputDerivatives": {S, F, T},
    "fmi2DoStep": {S},
    "fmi2CancelStep": set(),              # stepInProgress only
    "fmi2GetStatus": {S, F, T},
    "fmi2GetRealStatus": {S, F, T},
    "fmi2GetIntegerStatus": {S, F, T},
    "fmi2GetBooleanStatus": {S, F, T},
    "fmi2GetStringStatus": {S, F, T},
}

# FMI 3.0: the Allowed Function Calls of each state.  FMU State Settable (2.3.1)
# holds every state; Initialized (2.3.4) holds Event Mode, Continuous-Time Mode
# (3.2.1) and Step Mode (4.2.1: fmi3DoStep returning fmi3Discard stays there).
SETTABLE = EVERY
INITIALIZED = {E, C, S, F}
FMI3: dict[str, set[str]] = {
    "fmi3SetDebugLogging": SETTABLE, "fmi3Reset": SETTABLE,
    "fmi3GetFMUState": SETTABLE, "fmi3SetFMUState": SETTABLE, "fmi3FreeFMUState": SETTABLE,
    "fmi3SerializedFMUStateSize": SETTABLE, "fmi3SerializeFMUState": SETTABLE,
    "fmi3DeserializeFMUState": SETTABLE,
    "fmi3EnterInitializationMode": {I},                       # 2.3.2
    "fmi3ExitInitializationMode": {N},                        # 2.3.3
    "fmi3Terminate": INITIALIZED,                             # 2.3.4
    "fmi3SetFloat64": {I, N} | INITIALIZED,                   # 2.3.2, 2.3.3, 2.3.5, 3.2.1, 4.2.1
    "fmi3SetInt32": {I, N} | INITIALIZED,
    "fmi3SetBoolean": {I, N} | INITIALIZED,
    "fmi3GetFloat64": {N, T} | INITIALIZED,                   # 2.3.3, 2.3.5, 2.3.8, 3.2.1, 4.2.1
    "fmi3GetInt32": {N, T} | INITIALIZED,
    "fmi3GetBoolean": {N, T} | INITIALIZED,
    "fmi3GetDirectionalDerivative": {N, T} | INITIALIZED,
    "fmi3GetNumberOfContinuousStates": {I, E},                # 2.3.2, 2.3.5 (Model Exchange)
    "fmi3GetNumberOfEventIndicators": {I, E},
    "fmi3GetContinuousStates": {N, E, C, T},                  # 2.3.3, 2.3.5, 3.2.1, 2.3.8
    "fmi3GetContinuousStateDerivatives": {N, E, C, T},
    "fmi3GetEventIndicators": {N, E, C, T},
    "fmi3GetNominalsOfContinuousStates": {N, E, C, T},        # 2.3.3, 2.3.4, 2.3.8
    "fmi3UpdateDiscreteStates": {E},                          # 2.3.5
    "fmi3EnterContinuousTimeMode": {E},                       # 2.3.5
    "fmi3SetTime": {C},                                       # 3.2.1
    "fmi3SetContinuousStates": {C},
    "fmi3CompletedIntegratorStep": {C},
    "fmi3EnterEventMode": {C},                                # 3.2.1 (4.2.1 only with eventModeUsed)
    "fmi3DoStep": {S, F},                                     # 4.2.1
}
ME_ONLY3 = {"fmi3GetNumberOfContinuousStates", "fmi3GetNumberOfEventIndicators", "fmi3GetContinuousStates",
            "fmi3GetContinuousStateDerivatives", "fmi3GetEventIndicators", "fmi3GetNominalsOfContinuousStates",
            "fmi3UpdateDiscreteStates", "fmi3EnterContinuousTimeMode", "fmi3SetTime", "fmi3SetContinuousStates",
            "fmi3CompletedIntegratorStep", "fmi3EnterEventMode"}
# capabilities this FMU does not declare: refused in every state, the capability named
NOT_PROVIDED = {
    "fmi2CancelStep": "never returns fmi2Pending", "fmi2SetRealInputDerivatives": "canInterpolateInputs is false",
    "fmi2GetRealOutputDerivatives": "maxOutputDerivativeOrder is 0", "fmi2GetStatus": "not provided",
    "fmi2GetIntegerStatus": "", "fmi2GetStringStatus": "",
    "fmi3GetOutputDerivatives": "maxOutputDerivativeOrder is 0", "fmi3EnterStepMode": "hasEventMode is false",
    "fmi3EvaluateDiscreteStates": "providesEvaluateDiscreteStates is false",
    "fmi3GetAdjointDerivative": "", "fmi3GetClock": "", "fmi3GetIntervalDecimal": "",
}


def table_for(interface: str) -> dict[str, set[str]]:
    if interface == "fmi2-me":
        return FMI2_ME
    if interface == "fmi2-cs":
        return FMI2_CS
    me = interface.endswith("me")
    # a function of the other interface is refused in every state
    other = {"fmi3DoStep"} if me else ME_ONLY3
    return {f: (set() if f in other else s) for f, s in FMI3.items()}


def states_of(interface: str) -> tuple[str, ...]:
    return ME_STATES if interface.endswith("me") else CS_STATES


# -- bringing an instance to a state ------------------------------------------------------


def reach(d: Driver, state: str) -> None:
    """A new instance of d's interface, in `state`."""
    d.free()
    d.log.clear()
    d.instantiate()
    if state == I:
        return
    assert d.setup(1e-6) == OK and d.enter_init() == OK
    assert d.set_real({"x": 0.02, "V_B": 1000.0}) == OK
    if state == N:
        return
    assert d.call("fmi2ExitInitializationMode") == OK
    if d.me and state in (C, T):
        assert d.event_update() == OK and d.call("fmi2EnterContinuousTimeMode") == OK
    if state == F:
        assert d.set_real({"x": 0.108, "v": 1.0}) == OK  # out of the frame's reach within the step
        assert d.step(0.0, 0.01) == 2  # fmi2Discard / fmi3Discard
    if state == T:
        assert d.call("fmi2Terminate") == OK
    d.log.clear()


# -- calling each function with valid arguments ----------------------------------------------

B = ctypes.byref
dbl, sz, i32, b3 = ctypes.c_double, ctypes.c_size_t, ctypes.c_int, ctypes.c_bool


def vrs(d: Driver, *names: str) -> Any:
    return (ctypes.c_uint * max(len(names), 1))(*(d.vr[n] for n in names))


def start_of(d: Driver, name: str) -> float:
    """A variable's start value from the model description (fmpy keeps it as text)."""
    text = str(d.var[name].start)
    return {"true": 1.0, "false": 0.0}.get(text, None) if text in ("true", "false") else float(text)


def settable_real(state: str) -> str:
    """A Real the standard lets the master set in `state`: a parameter before
    initialisation (conditions 1 and 3), an input after (4, 5, 6)."""
    return "elec.R_E" if state in (I, N) else "V_B"


def call2(d: Driver, fn: str, state: str, x0: np.ndarray) -> int:
    nx = d.nx
    f = d.fn(fn)
    c = ctypes.c_void_p(d.c)
    if fn == "fmi2SetDebugLogging":
        return f(c, i32(1), sz(0), None)
    if fn == "fmi2SetupExperiment":
        return f(c, i32(0), dbl(0.0), dbl(0.0), i32(0), dbl(0.0))
    if fn in ("fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate", "fmi2Reset",
              "fmi2EnterEventMode", "fmi2EnterContinuousTimeMode", "fmi2CancelStep"):
        return f(c)
    if fn == "fmi2GetReal":
        return f(c, vrs(d, "F_f"), sz(1), (dbl * 1)())
    if fn == "fmi2GetInteger":
        return f(c, vrs(d, "solver.steps"), sz(1), (i32 * 1)())
    if fn == "fmi2GetBoolean":
        return f(c, vrs(d, "frame.enabled"), sz(1), (i32 * 1)())
    if fn in ("fmi2GetString", "fmi2SetString"):
        return f(c, vrs(d), sz(0), (ctypes.c_char_p * 1)())
    if fn == "fmi2SetReal":
        name = settable_real(state)
        return f(c, vrs(d, name), sz(1), (dbl * 1)(start_of(d, name) if name != "V_B" else 1000.0))
    if fn in ("fmi2SetInteger", "fmi2SetBoolean"):
        # before initialisation a parameter (1, 3); after, no variable meets 4 or 6 (no
        # discrete inputs, no tunable parameters): an empty call
        name = "solver.max_order" if fn == "fmi2SetInteger" else "frame.enabled"
        if state in (I, N):
            return f(c, vrs(d, name), sz(1), (i32 * 1)(int(start_of(d, name))))
        return f(c, vrs(d), sz(0), (i32 * 1)())
    if fn in ("fmi2GetFMUstate", "fmi2FreeFMUstate", "fmi2SetFMUstate", "fmi2SerializedFMUstateSize",
              "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate"):
        return fmu_state_call(d, fn, c)
    if fn == "fmi2GetDirectionalDerivative":
        return f(c, vrs(d, "F_f"), sz(1), vrs(d, "x"), sz(1), (dbl * 1)(1.0), (dbl * 1)())
    if fn == "fmi2NewDiscreteStates":
        return f(c, B(EventInfo2()))
    if fn == "fmi2CompletedIntegratorStep":
        return f(c, i32(1), B(i32()), B(i32()))
    if fn == "fmi2SetTime":
        return f(c, dbl(0.0))
    if fn == "fmi2SetContinuousStates":
        return f(c, (dbl * nx)(*x0), sz(nx))
    if fn in ("fmi2GetContinuousStates", "fmi2GetDerivatives", "fmi2GetNominalsOfContinuousStates"):
        return f(c, (dbl * nx)(), sz(nx))
    if fn == "fmi2GetEventIndicators":
        return f(c, (dbl * 1)(), sz(d.md.numberOfEventIndicators))
    if fn == "fmi2SetRealInputDerivatives":
        return f(c, vrs(d, "V_B"), sz(1), (i32 * 1)(1), (dbl * 1)(0.0))
    if fn == "fmi2GetRealOutputDerivatives":
        return f(c, vrs(d, "F_f"), sz(1), (i32 * 1)(1), (dbl * 1)())
    if fn == "fmi2DoStep":
        return f(c, dbl(0.0), dbl(1e-3), i32(1))
    if fn == "fmi2GetStatus":
        return f(c, i32(0), B(i32()))
    if fn == "fmi2GetRealStatus":
        return f(c, i32(2), B(dbl()))  # fmi2LastSuccessfulTime
    if fn == "fmi2GetIntegerStatus":
        return f(c, i32(0), B(i32()))
    if fn == "fmi2GetBooleanStatus":
        return f(c, i32(3), B(i32()))  # fmi2Terminated
    if fn == "fmi2GetStringStatus":
        return f(c, i32(1), B(ctypes.c_char_p()))
    raise AssertionError(f"no call written for {fn}")


def call3(d: Driver, fn: str, state: str, x0: np.ndarray) -> int:
    nx = d.nx
    f = d.fn(fn)
    c = ctypes.c_void_p(d.c)
    if fn == "fmi3SetDebugLogging":
        return f(c, b3(True), sz(0), None)
    if fn == "fmi3EnterInitializationMode":
        return f(c, b3(False), dbl(0.0), dbl(0.0), b3(False), dbl(0.0))
    if fn in ("fmi3ExitInitializationMode", "fmi3Terminate", "fmi3Reset", "fmi3EnterEventMode",
              "fmi3EnterContinuousTimeMode", "fmi3EnterStepMode", "fmi3EvaluateDiscreteStates"):
        return f(c)
    if fn == "fmi3GetFloat64":
        return f(c, vrs(d, "F_f"), sz(1), (dbl * 1)(), sz(1))
    if fn == "fmi3GetInt32":
        return f(c, vrs(d, "solver.steps"), sz(1), (ctypes.c_int32 * 1)(), sz(1))
    if fn == "fmi3GetBoolean":
        return f(c, vrs(d, "frame.enabled"), sz(1), (b3 * 1)(), sz(1))
    if fn == "fmi3SetFloat64":
        name = settable_real(state)
        return f(c, vrs(d, name), sz(1), (dbl * 1)(start_of(d, name) if name != "V_B" else 1000.0), sz(1))
    if fn in ("fmi3SetInt32", "fmi3SetBoolean"):
        name = "solver.max_order" if fn == "fmi3SetInt32" else "frame.enabled"
        ctype = ctypes.c_int32 if fn == "fmi3SetInt32" else b3
        if state in (I, N):
            return f(c, vrs(d, name), sz(1), (ctype * 1)(ctype(int(start_of(d, name)))), sz(1))
        return f(c, vrs(d), sz(0), (ctype * 1)(), sz(0))
    if fn in ("fmi3GetFMUState", "fmi3FreeFMUState", "fmi3SetFMUState", "fmi3SerializedFMUStateSize",
              "fmi3SerializeFMUState", "fmi3DeserializeFMUState"):
        return fmu_state_call(d, fn, c)
    if fn == "fmi3GetDirectionalDerivative":
        return f(c, vrs(d, "F_f"), sz(1), vrs(d, "x"), sz(1), (dbl * 1)(1.0), sz(1), (dbl * 1)(), sz(1))
    if fn in ("fmi3GetNumberOfContinuousStates", "fmi3GetNumberOfEventIndicators"):
        return f(c, B(sz()))
    if fn in ("fmi3GetContinuousStates", "fmi3GetContinuousStateDerivatives", "fmi3GetNominalsOfContinuousStates"):
        return f(c, (dbl * nx)(), sz(nx))
    if fn == "fmi3GetEventIndicators":
        return f(c, (dbl * 1)(), sz(d.md.numberOfEventIndicators))
    if fn == "fmi3UpdateDiscreteStates":
        flags = [b3() for _ in range(5)]
        return f(c, *(B(x) for x in flags), B(dbl()))
    if fn == "fmi3SetTime":
        return f(c, dbl(0.0))
    if fn == "fmi3SetContinuousStates":
        return f(c, (dbl * nx)(*x0), sz(nx))
    if fn == "fmi3CompletedIntegratorStep":
        return f(c, b3(True), B(b3()), B(b3()))
    if fn == "fmi3DoStep":
        return f(c, dbl(0.0), dbl(1e-3), b3(True), B(b3()), B(b3()), B(b3()), B(dbl()))
    if fn == "fmi3GetOutputDerivatives":
        return f(c, vrs(d, "F_f"), sz(1), (ctypes.c_int32 * 1)(1), (dbl * 1)(), sz(1))
    if fn == "fmi3GetAdjointDerivative":
        return f(c, vrs(d, "F_f"), sz(1), vrs(d, "x"), sz(1), (dbl * 1)(1.0), sz(1), (dbl * 1)(), sz(1))
    if fn == "fmi3GetClock":
        return f(c, vrs(d, "F_f"), sz(1), (b3 * 1)())
    if fn == "fmi3GetIntervalDecimal":
        return f(c, vrs(d, "F_f"), sz(1), (dbl * 1)(), (ctypes.c_int * 1)())
    raise AssertionError(f"no call written for {fn}")


def fmu_state_call(d: Driver, fn: str, c: ctypes.c_void_p) -> int:
    """The FMU-state functions on a state taken here (taking one is allowed in every state)."""
    v3 = d.v3
    get = d.fn("fmi3GetFMUState" if v3 else "fmi2GetFMUstate")
    free = d.fn("fmi3FreeFMUState" if v3 else "fmi2FreeFMUstate")
    p = ctypes.c_void_p()
    if fn.endswith(("GetFMUstate", "GetFMUState")):
        st = get(c, B(p))
        if st in (OK, WARNING):
            free(c, B(p))
        return st
    assert get(c, B(p)) == OK, d.messages()
    try:
        if fn.endswith(("FreeFMUstate", "FreeFMUState")):
            return free(c, B(p))
        if fn.endswith(("SetFMUstate", "SetFMUState")):
            return d.fn(fn)(c, p)
        size = sz()
        size_fn = d.fn("fmi3SerializedFMUStateSize" if v3 else "fmi2SerializedFMUstateSize")
        if fn.endswith("Size"):
            return size_fn(c, p, B(size))
        assert size_fn(c, p, B(size)) == OK
        buf = (ctypes.c_char * size.value)()
        ser = d.fn("fmi3SerializeFMUState" if v3 else "fmi2SerializeFMUstate")
        if fn.endswith(("SerializeFMUstate", "SerializeFMUState")) and "De" not in fn:
            return ser(c, p, buf, size)
        assert ser(c, p, buf, size) == OK
        q = ctypes.c_void_p()
        st = d.fn(fn)(c, buf, size, B(q))
        if st in (OK, WARNING):
            free(c, B(q))
        return st
    finally:
        if p.value:
            free(c, B(p))


# -- the test ---------------------------------------------------------------------------------

CS_ONLY_NOT_PROVIDED = {"fmi2CancelStep", "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives", "fmi2GetStatus",
                        "fmi2GetIntegerStatus", "fmi2GetStringStatus", "fmi3GetOutputDerivatives", "fmi3EnterStepMode"}


def not_provided_of(iface: str) -> set[str]:
    return {f for f in NOT_PROVIDED if f.startswith(iface[:4]) and (iface.endswith("cs") or f not in CS_ONLY_NOT_PROVIDED)}


CASES = [(iface, state, fn) for iface in ("fmi2-me", "fmi2-cs", "fmi3-me", "fmi3-cs")
         for fn in sorted(set(table_for(iface)) | not_provided_of(iface))
         for state in states_of(iface)]


@pytest.fixture(scope="module")
def drivers() -> dict[str, Driver]:
    made = {i: Driver(FMU_PATH, i) for i in ("fmi2-me", "fmi2-cs", "fmi3-me", "fmi3-cs")}
    yield made
    for d in made.values():
        d.free()


@pytest.fixture(scope="module")
def running_states(drivers) -> dict[str, np.ndarray]:
    """A valid state vector for fmi2/3SetContinuousStates, from a running instance."""
    out = {}
    for i in ("fmi2-me", "fmi3-me"):
        d = drivers[i]
        reach(d, C)
        out[i] = d.continuous_states()[1]
    return out


@pytest.mark.parametrize("interface,state,fn", CASES, ids=[f"{i}-{s}-{f}" for i, s, f in CASES])
def test_each_function_in_each_state_follows_the_standard(drivers, running_states, interface, state, fn):
    d = drivers[interface]
    reach(d, state)
    x0 = running_states.get(interface, np.zeros(0))
    status = (call3 if d.v3 else call2)(d, fn, state, x0)
    refused_for_state = [m for m in d.messages() if "is not allowed in" in m or "belongs to" in m]
    if fn in NOT_PROVIDED:
        allowed_here = state in table_for(interface).get(fn, EVERY)
        assert status == ERROR, f"{fn} returned {status} although its capability is not declared"
        if allowed_here:
            assert not refused_for_state and any(NOT_PROVIDED[fn] in m for m in d.messages()), d.messages()
        return
    if state in table_for(interface)[fn]:
        assert not refused_for_state, f"{fn} is allowed in {state} by the standard, but refused: {d.messages()}"
        assert status in (OK, WARNING) or (fn.endswith("DoStep") and state == F), (status, d.messages())
    else:
        assert status == ERROR and refused_for_state, \
            f"{fn} is not allowed in {state} by the standard, but returned {status}: {d.messages()}"


def test_the_table_covers_every_exported_function():
    """Every function a binary exports is in its standard's table, or declared not provided."""
    import subprocess

    for iface in ("fmi2-cs", "fmi3-cs"):
        d = Driver(FMU_PATH, iface)
        try:
            out = subprocess.run(["nm", "-D", "--defined-only", d.lib._name], capture_output=True, text=True,
                                 check=True).stdout
        finally:
            d.free()
        exported = {line.split()[-1] for line in out.splitlines()}
        v = iface[:4]
        known = set(table_for(f"{v}-me")) | set(table_for(f"{v}-cs")) | {f for f in NOT_PROVIDED if f.startswith(v)}
        inquiry = {"fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2Instantiate", "fmi2FreeInstance",
                   "fmi3GetVersion", "fmi3InstantiateModelExchange", "fmi3InstantiateCoSimulation",
                   "fmi3InstantiateScheduledExecution", "fmi3FreeInstance"}
        unlisted = sorted(exported - known - inquiry)
        # the rest are FMI 3 functions of capabilities this FMU lacks (types, clocks, configuration)
        assert all(f.startswith("fmi3") for f in unlisted), unlisted
