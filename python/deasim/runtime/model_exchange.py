"""A Model Exchange master for our FMUs (FMI 2.0 and 3.0): fmpy's CVODE
integrates the FMU's derivatives between communication points.

It does what a Modelica tool or Simulink does with the ME interface: the
inputs are set at each communication point (an input's discontinuity there
is an event: event mode, inputs, discrete-state update, the solver restarted),
and the FMU's step events (`completedIntegratorStep`), time events and state
events (event indicators, found by CVODE's root finding) are handled as the
standard says. fmpy's `simulate_fmu` does the same but caps CVODE at 500
internal steps per output interval, which a tight tolerance exceeds across
the film's 0.1 ms RC transient; here the cap is `max_steps`.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.sundials import CVodeSolver

from deasim.runtime.fmu import FMUError, start_up, variables_of


@dataclass(frozen=True)
class InputPoint:
    """The inputs set at a communication point; `event` when they jump there."""

    values: tuple[float, ...]
    event: bool = False


def run_model_exchange(path: Any, params: dict[str, Any], tolerance: float, grid: np.ndarray,
                       input_names: Sequence[str], initial: Sequence[float], inputs_at: Callable[[int], InputPoint],
                       output_names: Sequence[str], max_steps: int = 10**7) -> tuple[np.ndarray, list[str]]:
    """Runs the ME interface of the FMU at `path` over `grid`: `initial` are
    the inputs at initialisation, inputs_at(k) those set at grid[k] for the
    interval to grid[k + 1]. Returns one row of
    outputs per grid point (at a point, the values before its event, as a
    Co-Simulation step ending there reports them) and the FMU's warnings."""
    md = read_model_description(str(path))
    if md.modelExchange is None:
        raise ValueError(f"{path} has no Model Exchange interface")
    fmi3 = md.fmiVersion.startswith("3")
    variables = variables_of(md)
    log: list[tuple[int, str]] = []
    unzipdir = extract(str(path))
    try:
        fmu = _instantiate(md, unzipdir, fmi3, log)
        try:
            return _integrate(fmu, fmi3, md, variables, params, tolerance, grid, input_names, initial, inputs_at,
                              output_names, max_steps, log), [m for s, m in log if s == 1]
        except FMICallException as exc:
            raise FMUError(f"Model Exchange: {exc}".split(" failed")[0], exc.status,
                           [m for s, m in log if s >= 2][-3:]) from None
        except RuntimeError as exc:  # CVODE's failure, raised by fmpy's solver
            raise FMUError("Model Exchange integration", 3, [m for s, m in log if s >= 2][-3:] + [str(exc)]) from None
        finally:
            try:
                fmu.terminate()
            except FMICallException:
                pass
            fmu.freeInstance()
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)


def _instantiate(md: Any, unzipdir: str, fmi3: bool, log: list[tuple[int, str]]) -> Any:
    ident = md.modelExchange.modelIdentifier
    if fmi3:
        from fmpy.fmi3 import FMU3Model

        fmu = FMU3Model(guid=md.instantiationToken, unzipDirectory=unzipdir, modelIdentifier=ident,
                        instanceName="dea-me")
        fmu.instantiate(logMessage=lambda env, status, cat, msg: log.append((status, msg.decode(errors="replace"))))
        return fmu
    from fmpy.fmi2 import FMU2Model

    from deasim.runtime.fmu import fmi2_callbacks

    fmu = FMU2Model(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=ident, instanceName="dea-me")
    # kept on the instance for as long as it lives
    fmu.deasim_callbacks = fmi2_callbacks(
        lambda env, inst, status, cat, msg: log.append((status, msg.decode(errors="replace"))))
    fmu.instantiate(callbacks=fmu.deasim_callbacks)
    return fmu


def _integrate(fmu: Any, fmi3: bool, md: Any, variables: dict, params: dict[str, Any], tolerance: float,
               grid: np.ndarray, input_names: Sequence[str], initial: Sequence[float],
               inputs_at: Callable[[int], InputPoint],
               output_names: Sequence[str], max_steps: int, log: list) -> np.ndarray:
    t0 = float(grid[0])
    in_vr = [variables[n].vr for n in input_names]
    out_vr = [variables[n].vr for n in output_names]
    set_real = fmu.setFloat64 if fmi3 else fmu.setReal
    get_real = fmu.getFloat64 if fmi3 else fmu.getReal

    def set_params() -> None:
        for name, value in params.items():
            var = variables[name]
            typ = {"Real": "Float64" if fmi3 else "Real", "Integer": "Int32" if fmi3 else "Integer",
                   "Boolean": "Boolean"}[var.type]
            getattr(fmu, f"set{typ}")([var.vr], [value])

    start_up(lambda name, *args: getattr(fmu, name)(*args), 3 if fmi3 else 2, tolerance, t0, set_params,
             lambda: set_real(in_vr, list(initial)))
    next_time_event = _update_discrete_states(fmu, fmi3)
    fmu.enterContinuousTimeMode()

    nx, nz = md.numberOfContinuousStates, md.numberOfEventIndicators
    solver = CVodeSolver(nx=nx, nz=nz, get_x=fmu.getContinuousStates, set_x=fmu.setContinuousStates,
                         get_dx=fmu.getContinuousStateDerivatives if fmi3 else fmu.getDerivatives,
                         get_z=fmu.getEventIndicators, get_nominals=fmu.getNominalsOfContinuousStates,
                         set_time=fmu.setTime, input=_NoInput(), startTime=t0, relativeTolerance=tolerance,
                         maxNumSteps=max_steps)
    rows = np.empty((len(grid), len(out_vr)))
    rows[0] = get_real(out_vr)

    def apply_inputs(k: int) -> float | None:
        point = inputs_at(k)
        if point.event:
            time_event = _event(fmu, fmi3, set_real, (in_vr, list(point.values)))
            solver.reset(float(grid[k]))
            return time_event
        set_real(in_vr, list(point.values))
        return next_time_event

    next_time_event = apply_inputs(0)
    t = t0
    for k in range(1, len(grid)):
        t_next = float(grid[k])
        while t < t_next and not np.isclose(t, t_next, rtol=0, atol=1e-12 * max(1.0, abs(t_next))):
            target = t_next if next_time_event is None else min(t_next, next_time_event)
            state_event, _, t = solver.step(t, target)
            fmu.setTime(t)
            step_event = False
            if md.modelExchange.needsCompletedIntegratorStep is not False:
                step_event, terminate = fmu.completedIntegratorStep()
                if terminate:
                    raise FMUError("completedIntegratorStep", 3, ["the FMU asked to terminate"])
            time_event = next_time_event is not None and np.isclose(t, next_time_event)
            if state_event or step_event or time_event:
                next_time_event = _event(fmu, fmi3, None, None)
                solver.reset(t)
        t = t_next
        rows[k] = get_real(out_vr)
        if k < len(grid) - 1:
            next_time_event = apply_inputs(k)
    return rows


def _event(fmu: Any, fmi3: bool, set_real: Any, inputs: tuple[list[int], list[float]] | None) -> float | None:
    """Event mode: the inputs (if any) set, discrete states updated, back to continuous time."""
    fmu.enterEventMode()
    if inputs is not None:
        set_real(*inputs)
    next_time = _update_discrete_states(fmu, fmi3)
    fmu.enterContinuousTimeMode()
    return next_time


def _update_discrete_states(fmu: Any, fmi3: bool) -> float | None:
    while True:
        if fmi3:
            need, terminate, _, _, defined, next_time = fmu.updateDiscreteStates()
        else:
            need, terminate, _, _, defined, next_time = fmu.newDiscreteStates()
        if terminate:
            raise FMUError("event update", 3, ["the FMU asked to terminate"])
        if not need:
            return float(next_time) if defined else None


class _NoInput:
    """fmpy's solver applies its Input in the root function; the inputs here
    are set at communication points, between which the FMU extrapolates them."""

    def apply(self, t: float, *args: Any, **kwargs: Any) -> None:
        return None

