"""The four interfaces from one core: FMI 2.0 with Co-Simulation and Model
Exchange in one file, FMI 3.0 with both in another; the same variables;
Model Exchange integrated by fmpy's CVODE reproduces Co-Simulation; the
directional derivatives are the finite differences of the outputs and agree
with ModelStructure; FMI 3 Co-Simulation's state rollback, Discard and early
return."""

from __future__ import annotations

import math
import subprocess
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from deasim import Actuator, MotionProfile, VoltageProfile
from fmi_driver import (DISCARD, ERROR, INTERFACES, OK, WARNING, Driver, binary_of, check_directional_derivatives,
                        fmu_for)
from deasim.runtime.resources import default_parameters

PARAMS = default_parameters()
MM = 1e-3


@pytest.fixture(scope="module")
def fmu3(fmu_path) -> Path:
    path = fmu_for("fmi3-cs", fmu_path)
    assert path.exists(), f"{path} is missing: ./build.sh builds it"
    return path


# -- the files ---------------------------------------------------------------------------


def test_both_files_have_both_interfaces(fmu_path, fmu3):
    """(fmpy's validation of every file: test_platforms.py)"""
    md2, md3 = read_model_description(str(fmu_path)), read_model_description(str(fmu3))
    assert md2.fmiVersion == "2.0" and md3.fmiVersion == "3.0"
    for md in (md2, md3):
        assert md.coSimulation.modelIdentifier == md.modelExchange.modelIdentifier == "ConstantForceDEA"
        assert md.variableNamingConvention == "structured"
        assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
        assert md.modelExchange.canGetAndSetFMUstate and md.modelExchange.canSerializeFMUstate
        assert md.numberOfContinuousStates == 9 and md.numberOfEventIndicators == 0
    assert md2.coSimulation.providesDirectionalDerivative and md2.modelExchange.providesDirectionalDerivative
    with zipfile.ZipFile(fmu3) as z:
        names = set(z.namelist())
        root = ET.fromstring(z.read("modelDescription.xml"))
    for kind in ("CoSimulation", "ModelExchange"):  # fmpy does not read this FMI 3 attribute
        assert root.find(kind).get("providesDirectionalDerivatives") == "true"
    assert "binaries/x86_64-linux/ConstantForceDEA.so" in names
    assert root.get("instantiationToken") == md3.guid and md3.guid == md2.guid
    assert root.find("CoSimulation").get("mightReturnEarlyFromDoStep") == "true"


def test_fmi3_declares_the_same_variables_units_defaults_and_semantics(fmu_path, fmu3):
    md2, md3 = read_model_description(str(fmu_path)), read_model_description(str(fmu3))
    v2 = {v.name: v for v in md2.modelVariables}
    v3 = {v.name: v for v in md3.modelVariables if v.causality != "independent"}
    assert list(v2) == list(v3)
    types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
    for name, a in v2.items():
        b = v3[name]
        assert (a.valueReference, a.causality, a.variability, types[a.type]) == \
               (b.valueReference, b.causality, b.variability, b.type), name
        assert (a.unit or (a.declaredType.unit if a.declaredType else None)) == \
               (b.unit or (b.declaredType.unit if b.declaredType else None)), name
        if a.start is not None:
            assert str(a.start).lower() == str(b.start).lower() or float(a.start) == float(b.start), name
    for name, value in PARAMS.items():
        start = v3[name].start
        assert (start in ("true", "false") and (start == "true") == value) or float(start) == value, name
    assert {u.name for u in md2.unitDefinitions} == {u.name for u in md3.unitDefinitions}
    (time,) = [v for v in md3.modelVariables if v.causality == "independent"]
    assert time.name == "time" and time.valueReference == 0


FMI3_FUNCTIONS = """fmi3GetVersion fmi3SetDebugLogging fmi3InstantiateModelExchange fmi3InstantiateCoSimulation
fmi3InstantiateScheduledExecution fmi3FreeInstance fmi3EnterInitializationMode fmi3ExitInitializationMode
fmi3EnterEventMode fmi3Terminate fmi3Reset fmi3GetFloat32 fmi3GetFloat64 fmi3GetInt8 fmi3GetUInt8 fmi3GetInt16
fmi3GetUInt16 fmi3GetInt32 fmi3GetUInt32 fmi3GetInt64 fmi3GetUInt64 fmi3GetBoolean fmi3GetString fmi3GetBinary
fmi3GetClock fmi3SetFloat32 fmi3SetFloat64 fmi3SetInt8 fmi3SetUInt8 fmi3SetInt16 fmi3SetUInt16 fmi3SetInt32
fmi3SetUInt32 fmi3SetInt64 fmi3SetUInt64 fmi3SetBoolean fmi3SetString fmi3SetBinary fmi3SetClock
fmi3GetNumberOfVariableDependencies fmi3GetVariableDependencies fmi3GetFMUState fmi3SetFMUState fmi3FreeFMUState
fmi3SerializedFMUStateSize fmi3SerializeFMUState fmi3DeserializeFMUState fmi3GetDirectionalDerivative
fmi3GetAdjointDerivative fmi3EnterConfigurationMode fmi3ExitConfigurationMode fmi3GetIntervalDecimal
fmi3GetIntervalFraction fmi3GetShiftDecimal fmi3GetShiftFraction fmi3SetIntervalDecimal fmi3SetIntervalFraction
fmi3SetShiftDecimal fmi3SetShiftFraction fmi3EvaluateDiscreteStates fmi3UpdateDiscreteStates
fmi3EnterContinuousTimeMode fmi3CompletedIntegratorStep fmi3SetTime fmi3SetContinuousStates
fmi3GetContinuousStateDerivatives fmi3GetEventIndicators fmi3GetContinuousStates fmi3GetNominalsOfContinuousStates
fmi3GetNumberOfEventIndicators fmi3GetNumberOfContinuousStates fmi3EnterStepMode fmi3GetOutputDerivatives
fmi3DoStep fmi3ActivateModelPartition""".split()


def test_fmi3_binary_is_self_contained_and_exports_exactly_fmi3(fmu_path, tmp_path):
    so = binary_of(fmu_path, "fmi3-cs", tmp_path)
    out = subprocess.run(["ldd", str(so)], capture_output=True, text=True, check=True).stdout
    libs = [line.split()[0] for line in out.strip().splitlines()]
    assert all(any(a in lib for a in ("linux-vdso.so", "libc.so", "libm.so", "ld-linux")) for lib in libs), out
    syms = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True, check=True).stdout
    symbols = {line.split()[-1] for line in syms.strip().splitlines()}
    assert symbols == set(FMI3_FUNCTIONS), sorted(symbols ^ set(FMI3_FUNCTIONS))


# -- FMI 3 Co-Simulation equals FMI 2 (Model Exchange in stock fmpy: test_model_exchange_in_fmpy.py) --


def random_acceleration(seed: int = 5) -> tuple[MotionProfile, VoltageProfile]:
    """Moves to random positions with random peak speeds and accelerations
    (jumps of a at every segment), and voltage switches between them."""
    rng = np.random.default_rng(seed)
    motion = MotionProfile(0.020).hold(0.3)
    for _ in range(6):
        motion.move(float(rng.uniform(0.015, 0.034)), float(rng.uniform(1e-3, 8e-3)), float(rng.uniform(5e-3, 5e-2)))
        motion.hold(float(rng.uniform(0.0, 0.4)))
    volts = VoltageProfile(0.0).set(0.3, 5000.0).set(round(0.4 * motion.end_time, 2), 2000.0) \
        .set(round(0.7 * motion.end_time, 2), 6000.0)
    return motion, volts


def test_fmi3_co_simulation_equals_fmi2_bit_for_bit(fmu_path, fmu3):
    motion, volts = random_acceleration()
    with Actuator(fmu_path, tolerance=1e-9) as act:
        table = act.input_table(motion, volts, dt=0.02)
        outs = list(act.outputs)
    kw = dict(stop_time=float(motion.end_time), output_interval=0.02, input=table, relative_tolerance=1e-9,
              output=outs, logger=lambda *a: None)
    r2 = simulate_fmu(str(fmu_path), fmi_type="CoSimulation", **kw)
    r3 = simulate_fmu(str(fmu3), fmi_type="CoSimulation", **kw)
    for o in outs:
        assert np.array_equal(r2[o], r3[o]), o


# -- directional derivatives ------------------------------------------------------------------

# x: at a held charge the source current i_B = (V_B - q / C_DE(x)) / R_E is a
# small difference whose curvature in x, 6 V_DE / (R_E x^2), makes a 1e-6 m
# central difference of R_E i_B^2 off by 1e-4; 1e-8 m brings that to 1e-8,
# still 1e4 times above rounding
KNOWN_STEP = {"V_B": 1.0, "x": 1e-8, "v": 1e-6, "a": 1e-4}


def input_step(drv: Driver, known: str) -> float:
    """The central difference's step of an input: V_B's relative to its value."""
    return KNOWN_STEP[known] * max(1.0, abs(drv.get(known))) if known == "V_B" else KNOWN_STEP[known]


# a film with every optional term in use (a third Ogden term, Prony branches
# 3 and 4), so that every dependency the model structure declares is live
EVERY_TERM = {"ogden.mu3": -800.0, "ogden.alpha3": -2.0, "prony.c3": 0.1, "prony.nu3": 5.0,
              "prony.c4": 0.05, "prony.nu4": 0.01}


def point(drv: Driver, V: float = 4500.0, params: dict | None = None) -> None:
    """An instance mid-run: moving, charged, the film relaxing, the frame deflected."""
    assert drv.init(params=params, inputs={"x": 0.018, "V_B": 0.0}) == OK
    t = 0.0
    for k in range(6):
        drv.set_real({"x": 0.018 + 2e-3 * t + 0.5e-2 * t * t, "v": 2e-3 + 1e-2 * t, "a": 1e-2, "V_B": V})
        assert drv.step(t, 0.05) in (OK, WARNING), drv.messages()[-2:]
        t += 0.05
    x = 0.018 + 2e-3 * t + 0.5e-2 * t * t
    drv.set_real({"x": x, "v": 2e-3 + 1e-2 * t, "a": 1e-2, "V_B": V})


# the film as a uniaxial and as an equibiaxial test specimen, slack allowed
# (in tension at the point, at 1 kV); without the frame F_a does not depend on
# a, so there a declared dependency may be zero
SPECIMENS = {"every-term": EVERY_TERM,
             "uniaxial": {**EVERY_TERM, "film.deformation": 1, "film.lambda_p": 1.0, "frame.enabled": False,
                          "film.slack": True},
             "equibiaxial": {**EVERY_TERM, "film.deformation": 2, "film.lambda_p": 1.0, "frame.enabled": False,
                             "film.slack": True}}


@pytest.mark.parametrize("film", SPECIMENS)
@pytest.mark.parametrize("interface", INTERFACES)
def test_directional_derivatives_are_the_finite_differences_and_agree_with_model_structure(fmu_path, interface, film):
    drv = Driver(fmu_path, interface)
    try:
        all_live = film == "every-term"
        point(drv, V=4500.0 if all_live else 1000.0, params=SPECIMENS[film])
        assert drv.get("F_f") > 0.0
        checked = check_directional_derivatives(drv, lambda k: input_step(drv, k), every_declared_live=all_live)
        # a seed vector: the derivative is linear in it
        pair = drv.dd(["F_f", "i_B"], ["x", "V_B"], [2.0, -3.0])
        expect = 2.0 * drv.dd(["F_f", "i_B"], ["x"], [1.0]) - 3.0 * drv.dd(["F_f", "i_B"], ["V_B"], [1.0])
        np.testing.assert_allclose(pair, expect, rtol=1e-12)
        print(f"{interface}: {checked} declared pairs agree with central differences to 1e-6")
        assert checked >= (40 if drv.me else 20)
    finally:
        drv.free()


@pytest.mark.parametrize("interface", ["fmi2-cs", "fmi3-me"])
def test_directional_derivatives_refuse_what_is_not_an_unknown_or_a_known(fmu_path, interface):
    import ctypes

    drv = Driver(fmu_path, interface)
    try:
        point(drv)
        u = (ctypes.c_uint * 1)(drv.vr["elec.R_E"])
        k = (ctypes.c_uint * 1)(drv.vr["x"])
        s, out = (ctypes.c_double * 1)(1.0), (ctypes.c_double * 1)()
        args = (u, ctypes.c_size_t(1), k, ctypes.c_size_t(1), s) + ((ctypes.c_size_t(1), out, ctypes.c_size_t(1))
                                                                      if drv.v3 else (out,))
        assert drv.call("fmi2GetDirectionalDerivative", *args) == ERROR
        assert any("elec.R_E" in m and "is not an output" in m for m in drv.messages(ERROR))
    finally:
        drv.free()


# -- FMI 3 Co-Simulation -----------------------------------------------------------------------


def run_steps(drv: Driver, t0: float, n: int, h: float) -> list[list[float]]:
    names = ["F_a", "F_f", "q", "i_B", "F_ve", "E_B"]
    rows, t = [], t0
    for _ in range(n):
        drv.set_real({"x": 0.015 + 1e-3 * t, "v": 1e-3, "V_B": 4000.0})
        assert drv.step(t, h) in (OK, WARNING), drv.messages()[-2:]
        t += h
        rows.append(drv.get_real(names))
    return rows


def test_fmi3_state_rollback_and_serialization_reproduce_the_continued_run_bit_for_bit(fmu_path):
    drv, other = Driver(fmu_path, "fmi3-cs"), Driver(fmu_path, "fmi3-cs", name="other")
    try:
        assert drv.init(inputs={"x": 0.015}) == OK
        run_steps(drv, 0.0, 20, 0.05)
        s = drv.get_state()
        first = run_steps(drv, 1.0, 30, 0.05)
        assert drv.set_state(s) == OK
        assert run_steps(drv, 1.0, 30, 0.05) == first
        blob = drv.serialize(s)
        st, s2 = other.deserialize(blob)
        assert st == OK and other.set_state(s2) == OK
        assert run_steps(other, 1.0, 30, 0.05) == first
        damaged = bytearray(blob)
        damaged[-12] ^= 0x40
        assert other.deserialize(bytes(damaged))[0] == ERROR and any("damaged" in m for m in other.messages(ERROR))
        assert other.deserialize(blob[:-1])[0] == ERROR
        assert other.free_state(s2) == OK and drv.free_state(s) == OK
        # the state of one interface is not the other's
        me = Driver(fmu_path, "fmi3-me", name="me")
        try:
            st, s3 = me.deserialize(blob)
            assert st == ERROR and any("Co-Simulation state" in m for m in me.messages(ERROR))
        finally:
            me.free()
        assert drv.reset() == OK
        assert drv.init(inputs={"x": 0.015}) == OK
    finally:
        drv.free()
        other.free()


def test_fmi3_discard_reports_the_last_successful_time_and_a_retry_goes_on(fmu_path):
    drv = Driver(fmu_path, "fmi3-cs")
    try:
        assert drv.init(inputs={"x": 0.02}) == OK
        run_steps(drv, 0.0, 4, 0.05)
        drv.set_real({"x": 0.112, "v": 1.0})  # out of the frame's reach within the step
        assert drv.step(0.2, 0.01) == DISCARD
        assert drv.last_successful == pytest.approx(0.2) and not drv.terminated and not drv.early
        assert any("largest position within the step" in m for m in drv.messages(DISCARD))
        drv.set_real({"x": 0.0152, "v": 0.0})
        assert drv.step(0.2, 0.01) == OK and drv.last_successful == pytest.approx(0.21)
    finally:
        drv.free()


def test_fmi3_a_step_past_stop_time_terminates(fmu_path):
    drv = Driver(fmu_path, "fmi3-cs")
    try:
        assert drv.setup(1e-8, 0.0, 1.0) == OK and drv.enter_init() == OK and drv.exit_init() == OK
        assert drv.step(0.0, 2.0) == DISCARD and drv.terminated
    finally:
        drv.free()


def tension_loss_case() -> tuple[MotionProfile, VoltageProfile, dict]:
    """The film alone at 6 kV, closing at 8 mm/s: it loses tension inside a step (near t = 1.1 s)."""
    return MotionProfile(0.030).hold(0.2).ramp(0.014, 8e-3), VoltageProfile(6000.0), {"frame.enabled": False}


def test_early_return_at_the_loss_of_tension_in_fmpy(fmu_path, fmu3):
    """With earlyReturnAllowed, fmi3DoStep stops where the film force crosses
    zero (CVODE's root finding) and says so; fmpy's master records that
    instant and goes on from it."""
    motion, volts, params = tension_loss_case()
    with Actuator(fmu_path, **params) as act:
        table = act.input_table(motion, volts, dt=0.5)
    kw = dict(fmi_type="CoSimulation", stop_time=float(motion.end_time), output_interval=0.5, input=table,
              start_values=params, output=["F_f", "E_field"], relative_tolerance=1e-9, logger=lambda *a: None)
    plain = simulate_fmu(str(fmu3), **kw)
    early = simulate_fmu(str(fmu3), early_return_allowed=True, **kw)
    extra = sorted(set(np.round(early["time"], 12)) - set(np.round(plain["time"], 12)))
    assert len(extra) >= 1, early["time"]
    t_root = extra[0]
    k = int(np.flatnonzero(np.isclose(early["time"], t_root))[0])
    assert abs(early["F_f"][k]) <= 1e-6 * np.ptp(early["F_f"]), early["F_f"][k]
    assert early["F_f"][k - 1] > 0 > plain["F_f"][np.searchsorted(plain["time"], t_root)]
    print(f"early return at t = {t_root:.9f} s where F_f = {early['F_f'][k]:.3g} N")


def test_early_return_flags_in_the_raw_call(fmu_path):
    motion, volts, params = tension_loss_case()
    drv = Driver(fmu_path, "fmi3-cs", early_return=True)
    try:
        assert drv.init(params=params, inputs={"x": 0.030, "V_B": 6000.0}) == OK
        t, returns = 0.0, []
        while t < motion.end_time - 1e-9:
            x, v, a = motion.state(t)
            drv.set_real({"x": x, "v": v, "a": a})
            h = min(0.5, motion.end_time - t)
            st = drv.step(t, h)
            assert st in (OK, WARNING), drv.messages()[-2:]
            if drv.early:
                returns.append(drv.last_successful)
                assert t < drv.last_successful < t + h
            t = drv.last_successful
        assert returns and abs(drv.get("F_f")) < 10.0
    finally:
        drv.free()
    # without earlyReturnAllowed the same steps run to their ends
    plain = Driver(fmu_path, "fmi3-cs", early_return=False)
    try:
        assert plain.init(params=params, inputs={"x": 0.030, "V_B": 6000.0}) == OK
        x, v, a = motion.state(0.2)
        plain.set_real({"x": x, "v": v, "a": a})
        assert plain.step(0.0, 0.2) == OK and not plain.early
    finally:
        plain.free()


def test_model_exchange_reports_leaving_the_domain_as_discard(fmu_path):
    drv = Driver(fmu_path, "fmi2-me")
    try:
        assert drv.init(inputs={"x": 0.02}) == OK
        drv.set_real({"x": 0.2})
        st, dx = drv._array("fmi2GetDerivatives", drv.nx)
        assert st == DISCARD and any("input x = 0.2 m is out of range" in m for m in drv.messages(DISCARD))
        drv.set_real({"x": 0.02})
        assert drv._array("fmi2GetDerivatives", drv.nx)[0] == OK
        assert all(math.isfinite(v) for v in drv.get_real(drv.outputs()))
    finally:
        drv.free()
