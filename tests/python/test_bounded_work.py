"""Bounded work: every call returns, whatever in-range value it was given.

The ranges (docs/performance.md, "Bounded work"): solver.h_max is 0 or at least 2^-40 s
and, at a step, at least the FMU clock's resolution 2^-40 max(1, |t|) there;
solver.max_steps 1 to 10^6 internal steps per doStep; max_err_test_fails and
max_conv_fails 1 to 100 failures per internal step; max_order 1 to 5.  Within
them the work of one doStep is bounded: at most max_steps internal steps,
each with at most 1 + max_err_test_fails + max_conv_fails attempts of at most
CVODE's 3 Newton iterations, one evaluation of the rates each, plus the few
evaluations of each restart.  The budget the tests hold a step to, in rate
evaluations (solver.rhs_evals):

    max_steps * (1 + max_err_test_fails + max_conv_fails) * 4 + 64 * (restarts + 1)

Each case runs in a child process that must end within CHILD_SECONDS: a step
that never returned would hang it.

1. Every parameter of the three models, on all four interfaces, at its
   declared min and max, at the nearest representable values inside its
   range (denormals included), at huge and tiny magnitudes, and at the values
   that reach a solver limit: each call returns, a refused value is refused
   with a message, an accepted one steps within the budget.
2. Forged states: random edits of a serialized state's payload with the
   checksum recomputed: each is refused with a message, or its next steps
   run within the budget (derandomized in CI, hypothesis_profiles.py).
"""

from __future__ import annotations

import ctypes
import math
import multiprocessing as mp
import struct
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from deasim.runtime.resources import default_fmu_path, shipped_models
from fmi_driver import DISCARD, ERROR, OK, WARNING, Driver
from hypothesis_profiles import examples

DATA = default_fmu_path().parent
MODELS = {model: DATA / f"{model}.fmu" for model in shipped_models()}  # fmu_src/models.txt
INTERFACES = ("fmi2-cs", "fmi2-me", "fmi3-cs", "fmi3-me")
CHILD_SECONDS = 120.0
TINY = 5e-324  # the smallest positive double, a denormal


def inputs_of(model: str, k: int) -> dict[str, float]:
    """Inputs that change from step to step: a voltage step, a moving platform."""
    if model == "ConstantForceDEA":
        return {"V_B": 6000.0 * (k > 0), "x": 0.02 + 1e-5 * k, "v": 1e-3, "a": 0.0}
    if model == "ConstantForceDEA_Load":
        return {"V_B": 6000.0 * (k > 0), "F_ext": 0.1 * k}
    return {"x": 0.02 + 1e-3 * k, "v": 0.1}


def budget(limits: dict[str, float], restarts: int) -> float:
    """The most rate evaluations a doStep may take with these limits."""
    return (limits["solver.max_steps"] * (1 + limits["solver.max_err_test_fails"] + limits["solver.max_conv_fails"]) * 4
            + 64 * (restarts + 1))


def values_for(var: Any) -> list[float]:
    """The values a parameter is tried at: its declared bounds and their
    nearest neighbours inside, and magnitudes from denormal to huge."""
    vals: list[float] = []
    if var.type == "Boolean":
        return [0, 1]
    lo = float(var.min) if var.min is not None else None
    hi = float(var.max) if var.max is not None else None
    for b, inward in ((lo, math.inf), (hi, -math.inf)):
        if b is not None:
            vals += [b, math.nextafter(b, inward)]
    vals += [TINY, -TINY, 2.2250738585072014e-308, 1e-300, 1e300, -1e300, 1.7976931348623157e308]
    if var.type in ("Integer", "Int32"):
        ints = {int(v) for v in vals if abs(v) < 2**31 and v == int(v)} | {1, 2**31 - 1, 0, -1}
        return sorted(ints)
    start = float(var.start)
    vals += [math.nextafter(start, math.inf), math.nextafter(start, -math.inf), -start]
    if var.name == "solver.h_max":  # the floor, just below it, and short steps that reach max_steps
        vals += [2.0**-40, math.nextafter(2.0**-40, 0.0), 1e-9, 1e-6]
    return vals


def run_values(model: str, interface: str, name: str, values: list[float], queue: Any) -> None:
    """In the child: each value on a fresh instance; what happened, per value."""
    results = []
    d = Driver(MODELS[model], interface)
    try:
        for value in values:
            d.free()
            d.log.clear()
            d.instantiate()
            results.append(one_case(d, model, name, value))
    finally:
        d.free()
    queue.put(results)


def limits_of(d: Driver) -> dict[str, float]:
    return {n: float(d.var[n].start) for n in ("solver.max_steps", "solver.max_err_test_fails", "solver.max_conv_fails")}


def one_case(d: Driver, model: str, name: str, value: float) -> tuple:
    assert d.setup(1e-6) == OK
    var = d.var[name]
    st_set = d.set_any({name: (bool(value) if var.type == "Boolean" else int(value) if var.type in ("Integer", "Int32")
                               else value)})
    limits = limits_of(d)
    if name in limits and st_set == OK:
        limits[name] = value
    if st_set not in (OK, WARNING):
        return (value, "refused at set", st_set, bool(d.messages(ERROR)), 0.0)
    assert d.enter_init() == OK
    d.set_real(inputs_of(model, 0))
    st_init = d.exit_init()
    if st_init not in (OK, WARNING):
        return (value, "refused at initialisation", st_init, bool(d.messages(ERROR)), 0.0)
    if d.me:
        return me_calls(d, model, value)
    worst = 0.0
    t, h = 0.0, 0.01
    for k in range(3):
        d.set_real(inputs_of(model, k))
        before = (d.get_int("solver.rhs_evals"), d.get_int("solver.restarts"))
        st_step = d.step(t, h)
        if st_step not in (OK, WARNING):
            return (value, "step refused", st_step, bool(d.messages(DISCARD)), worst)
        evals = d.get_int("solver.rhs_evals") - before[0]
        restarts = d.get_int("solver.restarts") - before[1]
        worst = max(worst, evals / budget(limits, restarts))
        t += h
    return (value, "stepped", OK, True, worst)


def me_calls(d: Driver, model: str, value: float) -> tuple:
    """Model Exchange has no solver of its own: the environment's calls each
    return, with finite values, or refuse with a message."""
    d.set_time(0.01)
    d.set_real(inputs_of(model, 1))
    calls = []
    st_x, x = d.continuous_states()
    calls.append((st_x, np.all(np.isfinite(x))))
    st_dx, dx = d.derivatives_at(0.01, x)
    calls.append((st_dx, np.all(np.isfinite(dx))))
    ders = [v.name for v in d.derivatives]
    states = [v.name for v in d.states_in_derivative_order()]
    for state in states:
        col = (ctypes.c_double * len(ders))()
        n = len(ders)
        unknowns, knowns = d._refs(ders), d._refs([state])
        seed = (ctypes.c_double * 1)(1.0)
        extra = (ctypes.c_size_t(1), col, ctypes.c_size_t(n)) if d.v3 else (col,)
        st_dd = d.call("fmi2GetDirectionalDerivative", unknowns, ctypes.c_size_t(n), knowns, ctypes.c_size_t(1), seed,
                       *extra)
        calls.append((st_dd, all(math.isfinite(v) for v in col)))
    calls.append((d.completed_integrator_step()[0], True))
    for st_, finite in calls:
        if st_ in (OK, WARNING):
            if not finite:
                return (value, "a non-finite value behind OK", st_, False, 0.0)
        elif not d.messages(DISCARD):
            return (value, "refused", st_, False, 0.0)
    return (value, "evaluated", OK, True, 0.0)


def in_child(target: Any, args: tuple, what: str) -> Any:
    """target(*args, queue) in a forked child that must end within
    CHILD_SECONDS (a call that never returned would hang it); what it put."""
    ctx = mp.get_context("fork")
    q = ctx.Queue()
    p = ctx.Process(target=target, args=(*args, q))
    p.start()
    p.join(CHILD_SECONDS)
    if p.is_alive():
        p.kill()
        pytest.fail(f"{what}: a call did not return within {CHILD_SECONDS} s")
    assert p.exitcode == 0, f"{what}: the child died (exit code {p.exitcode})"
    return q.get(timeout=5)


def parameter_cases() -> list[tuple[str, str, str]]:
    from fmpy import read_model_description

    cases = []
    for model, path in MODELS.items():
        md = read_model_description(str(path))
        for v in md.modelVariables:
            if v.causality == "parameter":
                for interface in INTERFACES:
                    cases.append((model, interface, v.name))
    return cases


PARAMETER_CASES = parameter_cases()


@pytest.mark.parametrize("model,interface,name", PARAMETER_CASES,
                         ids=[f"{m}-{i}-{n}" for m, i, n in PARAMETER_CASES])
def test_every_parameter_at_its_limits_gives_steps_that_return_within_the_budget(model, interface, name):
    from fmpy import read_model_description

    var = {v.name: v for v in read_model_description(str(MODELS[model])).modelVariables}[name]
    values = values_for(var)
    results = in_child(run_values, (model, interface, name, values), f"{name} on {interface}")
    assert len(results) == len(values)
    for value, what, status, said, worst in results:
        if status not in (OK, WARNING):
            assert said, f"{name} = {value!r} on {interface}: {what} with status {status} and no message"
        assert worst <= 1.0, f"{name} = {value!r} on {interface}: {worst:.2f} times the budget"
    # the declared bounds are accepted where declared
    for value, what, status, _, _ in results:
        if var.min is not None and value == float(var.min) and name != "solver.h_max":
            assert what != "refused at set", f"{name} at its declared min {value} was refused"


# -- h_max against the clock ------------------------------------------------------------------


@pytest.mark.parametrize("interface", ["fmi2-cs", "fmi3-cs"])
def test_an_h_max_below_the_clock_resolution_is_refused_at_the_step_with_its_range(interface):
    """h_max = 2^-40 s is accepted (the clock's resolution below 2 s); at
    t = 2^20 s the resolution is 2^-20 s, and the step says so instead of
    trying steps that cannot advance the time."""
    d = Driver(MODELS["ConstantForceDEA"], interface)
    try:
        assert d.setup(1e-6, start=2.0**20) == OK
        assert d.set_real({"solver.h_max": 2.0**-40}) == OK
        assert d.enter_init() == OK and d.set_real({"x": 0.02}) == OK and d.exit_init() == OK
        assert d.step(2.0**20, 0.01) == DISCARD
        assert any("below the FMU's clock resolution" in m and "allowed is 0" in m for m in d.messages(DISCARD)), \
            d.messages()
    finally:
        d.free()


# -- forged states -------------------------------------------------------------------------------

from fmu_state_blob import HEADER, forge  # noqa: E402



def saved_blob(model: str) -> bytes:
    d = Driver(MODELS[model], "fmi2-cs")
    try:
        assert d.init(inputs=inputs_of(model, 0)) == OK
        for k in range(3):
            d.set_real(inputs_of(model, k))
            assert d.step(0.01 * k, 0.01) in (OK, WARNING)
        s = d.get_state()
        blob = d.serialize(s)
        d.free_state(s)
        return blob
    finally:
        d.free()


BLOBS = {m: saved_blob(m) for m in ("ConstantForceDEA", "ConstantForceDEA_Load")}
# what a field can be edited to: its low word (as in the denormal h_max = 3.5e-323), special doubles
SPECIAL = [struct.pack("<d", v) for v in (TINY, 7 * TINY, -0.0, 0.0, math.inf, -math.inf, math.nan, 1e308, -1e308,
                                          2.0**-40, 1e-300)] + [struct.pack("<i", v) for v in (0, -1, 1, 2**31 - 1)]


def restore_and_step(model: str, blob: bytes, queue: Any) -> None:
    d = Driver(MODELS[model], "fmi2-cs")
    try:
        st_, s = d.deserialize(blob)
        if st_ != OK:
            queue.put(("refused", bool(d.messages(ERROR)), 0.0))
            return
        st_ = d.set_state(s)
        d.free_state(s)
        if st_ != OK:
            queue.put(("refused", bool(d.messages(ERROR)), 0.0))
            return
        limits = {n: float(d.get_int(n)) for n in ("solver.max_steps", "solver.max_err_test_fails",
                                                   "solver.max_conv_fails")}
        _, t = d.real_status()
        worst = 0.0
        for k in range(3):
            d.set_real(inputs_of(model, k + 3))
            evals, restarts = d.get_int("solver.rhs_evals"), d.get_int("solver.restarts")
            st_ = d.step(t, 0.01)
            worst = max(worst, (d.get_int("solver.rhs_evals") - evals)
                        / budget(limits, d.get_int("solver.restarts") - restarts))
            if st_ not in (OK, WARNING):
                queue.put(("step refused", bool(d.messages(DISCARD) or d.messages(ERROR)), worst))
                return
            t += 0.01
        queue.put(("stepped", True, worst))
    finally:
        d.free()


@settings(max_examples=examples(120), suppress_health_check=[HealthCheck.too_slow])
@given(model=st.sampled_from(sorted(BLOBS)), offset=st.integers(0, 100_000), how=st.integers(0, 2),
       raw=st.binary(min_size=1, max_size=8), special=st.sampled_from(SPECIAL))
def test_a_forged_state_is_refused_with_a_message_or_steps_within_the_budget(model, offset, how, raw, special):
    blob = BLOBS[model]
    payload = bytearray(blob[HEADER.size:])
    offset %= len(payload)
    if how == 0:    # any bytes
        new = raw
    elif how == 1:  # a special value over an aligned double
        offset -= offset % 8
        new = special
    else:           # the low word of an aligned double: a denormal or a near value
        offset -= offset % 8
        new = raw[:4].ljust(4, b"\0")
    payload[offset:offset + len(new)] = new
    payload = payload[:len(blob) - HEADER.size]
    what, said, worst = in_child(restore_and_step, (model, forge(blob, bytes(payload))),
                                 f"a forged state (offset {offset}, {new!r})")
    assert said, f"{what} without a message (offset {offset}, {new!r})"
    assert worst <= 1.0, f"{worst:.2f} times the budget (offset {offset}, {new!r})"


@pytest.mark.parametrize("field,value,fragment", [
    ("solver.h_max", 7 * TINY, "solver.h_max = 3.45846e-323 is out of range: allowed range is 0 (no limit) or [2^-40"),
    ("solver.h_max", 1e-300, "solver.h_max = 1e-300 is out of range"),
    ("solver.max_conv_fails", 0, "solver.max_conv_fails = 0 is out of range: allowed range is integers 1 to 100"),
    ("solver.max_err_test_fails", 1000, "solver.max_err_test_fails = 1000 is out of range"),
    ("solver.max_steps", 2**31 - 1, "solver.max_steps = 2147483647 is out of range: allowed range is integers 1 to 1000000"),
])
def test_a_restored_state_is_checked_against_the_same_ranges_as_a_set_value(field, value, fragment):
    """The saved solver settings, edited and re-checksummed (the low word of
    h_max set to 7 made the next step hang before): refused, naming the field."""
    marks = {"solver.h_max": 1.2345678e-3, "solver.max_conv_fails": 77, "solver.max_err_test_fails": 43,
             "solver.max_steps": 55555}
    d = Driver(MODELS["ConstantForceDEA"], "fmi2-cs")
    try:
        assert d.init(params=marks, inputs={"x": 0.02}) == OK
        assert d.step(0.0, 0.01) == OK
        s = d.get_state()
        blob = d.serialize(s)
        d.free_state(s)
        payload = blob[HEADER.size:]
        if field == "solver.h_max":
            old, new = struct.pack("<d", marks[field]), struct.pack("<d", value)
        else:
            old, new = struct.pack("<i", marks[field]), struct.pack("<i", value)
        assert payload.count(old) == 1, f"{field}'s mark is not unique in the state"
        st_, _ = d.deserialize(forge(blob, payload.replace(old, new)))
        assert st_ == ERROR
        assert any(fragment in m for m in d.messages(ERROR)), d.messages(ERROR)[-2:]
        assert d.step(0.01, 0.01) == OK  # the instance is as it was
    finally:
        d.free()
