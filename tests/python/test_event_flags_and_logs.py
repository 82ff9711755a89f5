"""What the FMUs say at their events and in their logs.

- The event flags (FMI 2.0.4, 3.2.2 fmi2NewDiscreteStates' eventInfo; FMI
  3.0, 3.2.2 fmi3UpdateDiscreteStates): nominalsOfContinuousStatesChanged
  and valuesOfContinuousStatesChanged are true exactly when the nominals
  and the states changed.  Read back from stock fmpy's own event loop
  (simulate_fmu's Model Exchange, the instance observed, not changed):
  before each update the test reads the states and nominals, after it
  again, and compares with the flags.  Each model's events are there: the
  input events of repeated-time rows and the step events (position FMU),
  the impacts on the stops (load FMU); at each, in both FMUs, the
  histories are measured again from their values there (model_me_offsets),
  so the values change wherever a history has moved since the last event.
- The step event for a stiffness that moved since the master's last
  restart (model_exchange.c, stiffness_drifted): asked for exactly when
  the charge's rate of decay, -(1/R_E + 1/R_L) / C_DE(x), has moved by more
  than 15 % since the last event.
- No log noise: in Co-Simulation with loggingOn, no message is repeated at
  every step; the solver's restarts are in their own category,
  logSolverRestarts, logged only when it is named.
"""

from __future__ import annotations

import ctypes
import re
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fmpy import extract, instantiate_fmu, read_model_description, simulate_fmu

from deasim.experiments.scenarios import work_cycle_profiles
from deasim.runtime.profiles import VoltageProfile
from deasim.runtime.resources import SPRING_MODEL, fmu_path as packaged_fmu
from fmi_driver import OK, Driver, fmu_for
from test_model_exchange_in_fmpy import table

def observed_event_loop(path: Path, fmi3: bool, **kw: Any) -> tuple[list[dict[str, Any]], np.ndarray]:
    """simulate_fmu's Model Exchange on an instance whose event update is
    observed: per update the flags and whether states and nominals changed."""
    md = read_model_description(str(path))
    unzipdir = extract(str(path))
    fmu = instantiate_fmu(unzipdir, md, fmi_type="ModelExchange")
    nx = md.numberOfContinuousStates
    seen: list[dict[str, Any]] = []
    name = "updateDiscreteStates" if fmi3 else "newDiscreteStates"
    update = getattr(fmu, name)

    def read() -> tuple[np.ndarray, np.ndarray]:
        x, n = (ctypes.c_double * nx)(), (ctypes.c_double * nx)()
        fmu.getContinuousStates(x, nx)
        fmu.getNominalsOfContinuousStates(n, nx)
        return np.array(x[:]), np.array(n[:])

    def observed() -> Any:
        x0, n0 = read()
        flags = update()
        x1, n1 = read()
        seen.append(dict(nominals_flag=bool(flags[2]), values_flag=bool(flags[3]),
                         nominals_changed=not np.array_equal(n0, n1), values_changed=not np.array_equal(x0, x1)))
        return flags

    setattr(fmu, name, observed)
    try:
        res = simulate_fmu(str(path), fmi_type="ModelExchange", fmu_instance=fmu, model_description=md,
                           logger=lambda *a: None, **kw)
    finally:
        fmu.freeInstance()
    return seen, res


@pytest.mark.parametrize("fmi", [2, 3])
def test_event_flags_of_the_position_fmu_say_what_changed(fmu_path, fmi):
    motion, volts, _ = work_cycle_profiles(0.8e-3, 6000.0)
    tab = table(motion, volts, 0.0, motion.end_time, True)  # repeated-time rows: input events
    seen, _ = observed_event_loop(fmu_for(f"fmi{fmi}-me", fmu_path), fmi == 3, start_time=0.0,
                                  stop_time=motion.end_time, output_interval=1e-2, input=tab,
                                  relative_tolerance=1e-6)
    assert len(seen) >= 10, len(seen)  # initialisation, the input events and the step events
    for k, e in enumerate(seen):
        assert e["nominals_flag"] == e["nominals_changed"], (k, e)
        assert e["values_flag"] == e["values_changed"], (k, e)
    print(f"FMI {fmi} position FMU: {len(seen)} event updates, none changed the states or the nominals")


@pytest.mark.parametrize("fmi", [2, 3])
def test_event_flags_of_the_load_fmu_say_what_changed_at_its_impacts(load_fmu_path, fmi):
    params = {"load.m": 0.02, "load.c": 0.05, "load.F0": 1.0, "stop.e": 0.6, "x_start": 0.020,
              "stop.x_min": 0.018, "stop.x_max": 0.026}
    volts = VoltageProfile(0.0)
    for k in range(6):
        volts.set(0.05 + 0.2 * k, 6000.0 if k % 2 == 0 else 0.0)
    ts = np.round(np.arange(0.0, 1.25 + 5e-4, 1e-3), 9)
    tab = np.array([(t, volts.value(t), 0.3 * np.sin(7.0 * t)) for t in ts],
                   dtype=[("time", float), ("V_B", float), ("F_ext", float)])
    seen, res = observed_event_loop(fmu_for(f"fmi{fmi}-me", load_fmu_path), fmi == 3, start_time=0.0,
                                    stop_time=1.25, output_interval=1e-3, input=tab, relative_tolerance=1e-4,
                                    start_values=params, output=["x", "v", "E_impact"])
    impacts = [e for e in seen if e["values_changed"]]
    assert len(impacts) >= 2, f"the run must hit the stops: {len(impacts)} events changed the states"
    assert np.ptp(res["E_impact"]) > 0.0
    for k, e in enumerate(seen):
        assert e["nominals_flag"] == e["nominals_changed"], (k, e)
        assert e["values_flag"] == e["values_changed"], (k, e)
    print(f"FMI {fmi} load FMU: {len(seen)} event updates, {len(impacts)} changed the states (impacts), "
          f"none the nominals")


# -- the step event for a moved stiffness -----------------------------------------------------------


@pytest.mark.parametrize("interface", ["fmi2-me", "fmi3-me"])
def test_a_step_event_exactly_when_the_charge_rate_of_decay_moved_by_15_percent(fmu_path, interface):
    """C_DE grows as lambda^2 in pure shear: the decay rate 1/(R C_DE(x))
    falls by 15 % at x = x0 / sqrt(0.85); 1 % before that no event, 1 %
    after it one, and after the event (a restart) none at the same x."""
    x0 = 0.014
    drv = Driver(fmu_path, interface)
    try:
        assert drv.init(params={"frame.enabled": False}, inputs={"x": x0, "V_B": 4000.0}) == OK
        _, y0 = drv.continuous_states()
        C0 = drv.get("C_DE")
        for k, x in enumerate([x0 * 1.01, x0 / np.sqrt(0.85) * 0.99]):
            drv.set_time(0.01 * (k + 1))
            drv.set_real({"x": x})
            st, event = drv.completed_integrator_step()
            assert st == OK and not event, (x, drv.get("C_DE") / C0)
        x_far = x0 / np.sqrt(0.85) * 1.01
        drv.set_time(0.03)
        drv.set_real({"x": x_far})
        st, event = drv.completed_integrator_step()
        assert st == OK and event, drv.get("C_DE") / C0
        assert drv.call("fmi2EnterEventMode") == OK and drv.event_update() == OK
        assert not drv.states_changed
        assert drv.call("fmi2EnterContinuousTimeMode") == OK
        drv.set_time(0.04)
        st, event = drv.completed_integrator_step()
        assert st == OK and not event
    finally:
        drv.free()


@pytest.mark.parametrize("interface", ["fmi2-me", "fmi3-me"])
def test_model_exchange_histories_are_measured_from_the_last_event(fmu_path, interface):
    """model_me_offsets (dea_state_offsets, dea_model.c): Model Exchange's state.h1 and
    state.h2 are the histories' changes since the last event.  At an event
    the FMU measures them again from there: the environment's states become
    0, valuesOfContinuousStatesChanged says so, and every output and rate is
    the same bit for bit, since the physical state is.  A completed step
    asks for that event once a history has moved a modulus scale (|mu1| +
    |mu2|, eq. 13) from where it is measured: 1 % short of it no event, 1 %
    past it one.  The nominal of each is 3 % of the scale."""
    drv = Driver(fmu_path, interface)
    outputs = ["F_f", "F_ve", "F_em", "q", "i_B", "der(state.h1)", "der(state.h2)", "der(state.q)"]
    try:
        assert drv.init(params={"frame.enabled": False}, inputs={"x": 0.016, "V_B": 4000.0}) == OK
        scale = abs(drv.get("ogden.mu1")) + abs(drv.get("ogden.mu2"))
        _, y0 = drv.continuous_states()
        _, nominal = drv.nominals()
        names = [v.name for v in drv.states_in_derivative_order()]
        h = [names.index(n) for n in ("state.h1", "state.h2")]
        assert np.all(y0[h] == 0.0), y0  # relaxed at the start: measured from there
        assert np.allclose(nominal[h], 0.03 * scale, rtol=1e-12, atol=0)
        for k, (branch, share, event_expected) in enumerate([(0, 0.99, False), (1, 0.99, False),
                                                             (0, 1.01, True), (1, -1.01, True)]):
            y = y0.copy()
            y[h[branch]] = share * scale
            drv.set_time(0.01 * (k + 1))
            assert drv.set_states(y) == OK
            assert drv.get("state.h1") == y[h[0]] and drv.get("state.h2") == y[h[1]]
            st, event = drv.completed_integrator_step()
            assert st == OK and event == event_expected, (branch, share)
            if not event:
                continue
            before = drv.get_real(outputs)
            assert drv.call("fmi2EnterEventMode") == OK and drv.event_update() == OK
            assert drv.states_changed
            _, after_event = drv.continuous_states()
            assert np.all(after_event[h] == 0.0) and np.array_equal(np.delete(after_event, h), np.delete(y, h))
            assert drv.get_real(outputs) == before
            assert drv.call("fmi2EnterContinuousTimeMode") == OK
            # measured from the new place: the same physical history, no further event
            st, event = drv.completed_integrator_step()
            assert st == OK and not event
            assert drv.get_real(outputs) == before
            # the next event, with nothing moved, changes nothing
            assert drv.call("fmi2EnterEventMode") == OK and drv.event_update() == OK
            assert not drv.states_changed
            assert drv.call("fmi2EnterContinuousTimeMode") == OK
            y0 = after_event
    finally:
        drv.free()


# -- no log noise ---------------------------------------------------------------------------------------


def normalised(message: str) -> str:
    """A message with its numbers taken out: the same message at another time."""
    return re.sub(r"[-+]?\d[\d.eE+-]*", "#", message)


@pytest.mark.parametrize("model", ["spring-damper", "position"])
def test_co_simulation_with_logging_on_repeats_no_message_at_every_step(fmu_path, model):
    """30 s at 10 ms (3,000 steps) whose inputs change at every step, with
    loggingOn (fmpy's debug_logging): no message more than 10 times."""
    messages: list[str] = []
    if model == "spring-damper":
        path, T = packaged_fmu(model=SPRING_MODEL), 30.0
        ts = np.round(np.arange(0.0, T + 5e-3, 1e-2), 9)
        tab = np.array([(t, 0.02 + 0.005 * np.sin(t), 0.005 * np.cos(t)) for t in ts],
                       dtype=[("time", float), ("x", float), ("v", float)])
    else:
        motion, volts, _ = work_cycle_profiles(0.8e-3, 6000.0)
        path, T = fmu_path, 30.0
        tab = table(motion, volts, 0.0, T, True)
    simulate_fmu(str(path), fmi_type="CoSimulation", start_time=0.0, stop_time=T, output_interval=1e-2, input=tab,
                 debug_logging=True, logger=lambda comp, inst, status, cat, msg: messages.append(msg.decode()))
    counts = Counter(normalised(m) for m in messages)
    assert all(n <= 10 for n in counts.values()), counts.most_common(3)
    print(f"{model}: {len(messages)} messages in 3,000 steps with loggingOn; most repeated: {counts.most_common(2)}")


def test_solver_restarts_are_logged_when_their_category_is_named():
    drv = Driver(packaged_fmu(model=SPRING_MODEL), "fmi2-cs", logging_on=False)
    try:
        cats = (ctypes.c_char_p * 1)(b"logSolverRestarts")
        assert drv.call("fmi2SetDebugLogging", ctypes.c_int(1), ctypes.c_size_t(1), cats) == OK
        assert drv.init(inputs={"x": 0.02, "v": 0.0}) == OK
        for k in range(100):
            drv.set_real({"x": 0.02 + 1e-4 * (k % 7)})  # a jump of the held position at every step
            assert drv.step(0.01 * k, 0.01) == OK
        restarts = [m for _, c, m in drv.log if c == "logSolverRestarts"]
        assert len(restarts) >= 80, len(restarts)
    finally:
        drv.free()
