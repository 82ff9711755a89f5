"""Every bad value the FMU can be fed, table-driven, each case in a child
process so that a crash would show as a dead child and not take pytest down
Each case gives its documented status and a log message naming
the value and the allowed range; the outputs are never NaN."""

from __future__ import annotations

import ctypes
import math
import multiprocessing as mp
from dataclasses import dataclass, field
from typing import Any, Callable

import pytest

from fmi_driver import DISCARD, ERROR, OK, WARNING, RawFMU

OUTPUTS = ["F_a", "F_f", "F_ve", "F_em", "F_s", "q", "V_DE", "i_B", "C_DE", "lambda", "E_field", "P_B", "W_es"]


@dataclass
class Case:
    name: str
    action: Callable[[RawFMU], int]
    status: int
    fragments: tuple[str, ...]
    category: str = ""
    params: dict[str, Any] = field(default_factory=dict)
    inputs: dict[str, float] = field(default_factory=lambda: {"x": 0.02})
    mode: str = "running"  # where the action happens: "instantiated", "init" or "running"


def step_with(inputs: dict[str, float], t: float = 0.0, h: float = 0.01) -> Callable[[RawFMU], int]:
    def act(f: RawFMU) -> int:
        f.set_real(inputs)
        return f.step(t, h)
    return act


def set_param(name: str, value: Any) -> Callable[[RawFMU], int]:
    def act(f: RawFMU) -> int:
        t = f.var[name].type
        return f.set_bool({name: value}) if t == "Boolean" else f.set_int({name: value}) if t == "Integer" else f.set_real({name: value})
    return act


def exit_init(f: RawFMU) -> int:
    return f.call("fmi2ExitInitializationMode")


def c_number(v: float) -> str:
    """How the FMU writes a number: the shortest text that reads back, %g style."""
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return f"{v:g}" if float(f"{v:g}") == v else repr(v)


BAD_PARAMETERS = [
    ("film.x_ref", 0.0, "(0, inf)"), ("film.x_ref", -1e-3, "(0, inf)"), ("film.y_ref", -0.03, "(0, inf)"),
    ("film.z_ref", 0.0, "(0, inf)"), ("film.lambda_p", 0.5, "[1, inf)"), ("film.eps_r", 0.5, "[1, inf)"),
    ("film.m_eq", 0.0, "(0, inf)"), ("film.E_breakdown", -1.0, "(0, inf)"), ("elec.R_E", 0.0, "(0, inf)"),
    ("elec.R_L", -1.0, "(0, inf)"), ("prony.c1", -0.01, "[0, 1]"), ("prony.c2", 1.01, "[0, 1]"),
    ("prony.nu1", 0.0, "(0, inf)"), ("prony.nu2", -0.1, "(0, inf)"), ("frame.r_c", 0.0, "(0, inf)"),
    ("frame.r_r", -0.06, "(0, inf)"), ("frame.r_s0", 0.0, "(0, inf)"), ("frame.K1", -0.01, "[0, inf)"),
    ("frame.K3", math.nan, "[0, inf)"), ("frame.m_s", 0.0, "(0, inf)"), ("ogden.mu1", math.nan, "a finite number"),
    ("ogden.alpha2", math.inf, "a finite number"), ("g", -math.inf, "a finite number"),
    ("solver.h_max", -1.0, "0 (no limit) or [2^-40 = 9.094947e-13, inf) s"),
]

CASES: list[Case] = [
    # inputs that leave the domain during a step: fmi2Discard
    Case("x <= 0 within the step", step_with({"x": 0.005, "v": -1.0}), DISCARD,
         ("smallest position within the step", "(0, inf)"), params={"frame.enabled": False}),
    Case("x = 0", step_with({"x": 0.0}), DISCARD, ("input x = 0 m is out of range: allowed range is (0, inf)",),
         params={"frame.enabled": False}),
    Case("x beyond the frame's reach", step_with({"x": 0.12}), DISCARD, ("input x = 0.12 m", "reaches (0.00708, 0.11292) m")),
    Case("x below the frame's reach", step_with({"x": 0.007}), DISCARD, ("input x = 0.007 m", "reaches")),
    Case("x NaN", step_with({"x": math.nan}), DISCARD, ("input x = nan m is out of range",)),
    Case("V_B +inf", step_with({"V_B": math.inf}), DISCARD, ("input V_B = inf V is not finite",)),
    Case("v NaN", step_with({"v": math.nan}), DISCARD, ("input v = nan m/s is not finite",)),
    Case("a -inf", step_with({"a": -math.inf}), DISCARD, ("input a = -inf m/s2 is not finite",)),
    Case("field past breakdown", step_with({"V_B": 20000.0, "x": 0.03}), WARNING,
         ("exceeds film.E_breakdown = 3e+08 V/m",), category="logStatusWarning"),
    # step arguments: fmi2Error, the instance goes on
    Case("zero step", step_with({}, 0.0, 0.0), ERROR, ("communicationStepSize = 0 is out of range: allowed range is (0, inf)",)),
    Case("negative step", step_with({}, 0.0, -0.01), ERROR, ("communicationStepSize = -0.01 is out of range",)),
    Case("NaN step", step_with({}, 0.0, math.nan), ERROR, ("communicationStepSize = nan is out of range",)),
    Case("step not at the last communication point", step_with({}, 1.0, 0.01), ERROR,
         ("currentCommunicationPoint = 1 s is not the FMU's time 0 s",)),
    Case("step past the stop time", lambda f: f.step(0.0, 100.0), DISCARD, ("goes past stopTime = 60 s",)),
    # parameters that only fail together, at fmi2ExitInitializationMode
    Case("c1 + c2 > 1", exit_init, ERROR, ("prony.c1 + prony.c2 = 1.2", "[0, 1]"),
         params={"prony.c1": 0.6, "prony.c2": 0.6}, mode="init"),
    Case("links cannot reach x", exit_init, ERROR, ("input x = 0.03 m is out of range", "reaches (0.005, 0.025) m"),
         params={"frame.r_c": 0.01, "frame.r_r": 0.015, "frame.r_s0": 0.02}, inputs={"x": 0.03}, mode="init"),
    Case("links cannot reach r_s0", exit_init, ERROR, ("frame.r_s0 = 0.5 m is out of range", "reach (0.00708, 0.11292) m"),
         params={"frame.r_s0": 0.5}, mode="init"),
    Case("unstable Ogden response", exit_init, ERROR, ("ogden.mu1 * ogden.alpha1 = -176460",),
         params={"ogden.mu1": -103800.0}, mode="init"),
    Case("initial x <= 0", exit_init, ERROR, ("input x = -0.01 m is out of range: allowed range is (0, inf)",),
         params={"frame.enabled": False}, inputs={"x": -0.01}, mode="init"),
    # Integer and Boolean parameters
    Case("solver.max_steps = 0", set_param("solver.max_steps", 0), ERROR, ("solver.max_steps = 0 is out of range: allowed range is integers 1 to 1000000",), mode="init"),
    Case("solver.max_order = 6", set_param("solver.max_order", 6), ERROR, ("solver.max_order = 6", "integers 1 to 5"), mode="init"),
    Case("Boolean 2", set_param("frame.enabled", 2), ERROR, ("frame.enabled = 2 is out of range: allowed range is false or true",), mode="init"),
    # a fixed parameter after initialisation
    Case("fixed parameter after init", set_param("elec.R_E", 2e5), ERROR, ("elec.R_E has variability fixed",)),
    Case("fixed Boolean after init", set_param("frame.enabled", False), ERROR, ("frame.enabled has variability fixed",)),
    # references, pointers, arrays
    Case("unknown value reference", lambda f: f.call("fmi2GetReal", (ctypes.c_uint * 1)(77777), ctypes.c_size_t(1),
                                                       (ctypes.c_double * 1)()), ERROR, ("unknown value reference 77777",)),
    Case("unknown reference to set", lambda f: f.call("fmi2SetReal", (ctypes.c_uint * 1)(5), ctypes.c_size_t(1),
                                                       (ctypes.c_double * 1)(1.0)), ERROR, ("unknown value reference 5",)),
    Case("NULL value array", lambda f: f.call("fmi2GetReal", (ctypes.c_uint * 1)(101), ctypes.c_size_t(1), None), ERROR,
         ("value is NULL but 1 values were asked for",)),
    Case("NULL reference array", lambda f: f.call("fmi2SetReal", None, ctypes.c_size_t(2), (ctypes.c_double * 2)()), ERROR,
         ("vr is NULL but 2 values were asked for",)),
    Case("zero-length arrays", lambda f: f.call("fmi2GetBoolean", None, ctypes.c_size_t(0), None), OK, ()),
    Case("String variables", lambda f: f.call("fmi2GetString", (ctypes.c_uint * 1)(1), ctypes.c_size_t(1),
                                                (ctypes.c_char_p * 1)()), ERROR, ("no String variables",)),
    # calls in the wrong mode
    Case("setup after init", lambda f: f.setup(), ERROR, ("fmi2SetupExperiment is not allowed in mode 'step complete'",)),
    Case("step before init", lambda f: f.step(0.0, 0.1), ERROR, ("fmi2DoStep is not allowed in mode 'instantiated'",), mode="instantiated"),
    Case("step in initialization mode", lambda f: f.step(0.0, 0.1), ERROR, ("fmi2DoStep is not allowed in mode 'initialization mode'",), mode="init"),
    Case("tolerance out of range", lambda f: f.call("fmi2SetupExperiment", ctypes.c_int(1), ctypes.c_double(2.0),
                                                     ctypes.c_double(0.0), ctypes.c_int(0), ctypes.c_double(0.0)),
         ERROR, ("tolerance = 2 is out of range: allowed range is [1e-14, 0.1]",), mode="instantiated"),
] + [
    Case(f"{n} = {v}", set_param(n, v), ERROR, (f"{n} = {c_number(v)} is out of range: allowed range is {r}",), mode="init")
    for n, v, r in BAD_PARAMETERS
]


def run_case(case: Case, fmu_path: str, queue: Any) -> None:
    f = RawFMU(fmu_path)
    if case.mode != "instantiated":
        assert f.setup(stop=60.0) == OK
        for k, v in case.params.items():
            assert set_param(k, v)(f) == OK, f.messages()
        assert f.call("fmi2EnterInitializationMode") == OK
        f.set_real(case.inputs)
    saved = None
    if case.mode == "running":
        assert f.call("fmi2ExitInitializationMode") == OK, f.messages()
        saved = f.get_state()
    status = case.action(f)
    # outputs are readable whatever happened, and never NaN
    outputs = f.get_real(OUTPUTS) if case.mode == "running" else []
    # the instance survives a refused call: a valid step still works afterwards,
    # after fmi2Discard from the state taken before (FMI 2.0.4, 4.2.4: in
    # stepFailed fmi2DoStep is not allowed, fmi2SetFMUstate is)
    survives = True
    if case.mode == "running" and status in (ERROR, DISCARD):
        if status == DISCARD:
            assert f.set_state(saved) == OK, f.messages()
        f.set_real({"x": 0.02, "V_B": 0.0, "v": 0.0, "a": 0.0})
        _, t_now = f.real_status()
        survives = f.step(t_now, 0.01) in (OK, WARNING)
    if saved is not None:
        f.free_state(saved)
    queue.put((status, f.log, outputs, survives))
    f.free()


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_bad_value(case: Case, fmu_path):
    ctx = mp.get_context("fork")
    q = ctx.Queue()
    p = ctx.Process(target=run_case, args=(case, str(fmu_path), q))
    p.start()
    p.join(60)
    assert p.exitcode == 0, f"the host process died (exit code {p.exitcode})"
    status, log, outputs, survives = q.get(timeout=5)
    assert status == case.status, f"status {status}, expected {case.status}; log: {log}"
    messages = [m for _, _, m in log]
    for frag in case.fragments:
        assert any(frag in m for m in messages), f"no message with {frag!r}; log: {messages}"
    if case.category:
        assert any(c == case.category for _, c, _ in log)
    if case.status != OK:
        assert messages, "a refused call must say why"
    assert all(math.isfinite(v) for v in outputs), outputs
    assert survives, "after the refused call a valid step must still work"
