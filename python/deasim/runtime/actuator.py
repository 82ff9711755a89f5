"""One FMU instance of ConstantForceDEA, driven step by step through fmpy."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import numpy as np
from fmpy import read_model_description

from deasim.runtime.fmu import CoSimInstance, FMUError, Variable, variables_of
from deasim.runtime.parameters import ParameterSet, ParamSource, load_parameters
from deasim.runtime.profiles import MotionProfile, VoltageProfile, communication_grid, evaluation_times
from deasim.runtime.resources import POSITION_MODEL, fmu_path

INPUTS = ("V_B", "x", "v", "a")
INTERFACES = ("cs", "me")

__all__ = ["Actuator", "FMUError", "ParamSource", "Result", "Variable", "load_parameters"]


@dataclass(frozen=True)
class PreparedInputs:
    """The inputs of a run along two profiles (Actuator.prepare): the
    communication grid, where each step evaluates the profiles, the inputs
    (V_B, x, v, a) set for each step, and the input columns of the result."""

    motion: MotionProfile
    voltage: VoltageProfile
    grid: np.ndarray
    eval_t: np.ndarray
    steps: np.ndarray
    columns: np.ndarray


@dataclass
class Result:
    """A run's time series: one row per communication point (values at the end
    of the step that ends there), every output and the inputs, SI units."""

    data: np.ndarray
    units: dict[str, str]
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.data.dtype.names or ())

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[name]

    def __len__(self) -> int:
        return len(self.data)

    def to_csv(self, path: str | Path) -> Path:
        path = Path(path)
        header = ",".join(self.names)
        np.savetxt(path, np.column_stack([self.data[n] for n in self.names]), delimiter=",",
                   header=header, comments="", fmt="%.17g")
        return path


class Actuator(ParameterSet):
    """One instance of the position-driven FMU, reusable across runs (reset
    between them).

    Parameters are named as in the FMU contract: ``Actuator(params="p.json",
    **{"frame.enabled": False})``. `fmi` (2 or 3) picks the packaged FMU of
    that FMI version (an explicit `fmu` file says its own); `interface` is
    "cs" (Co-Simulation: the FMU's CVODE, stepped here) or "me" (Model
    Exchange: fmpy's CVODE integrates the FMU's derivatives, the inputs set
    at the same communication points; see deasim.runtime.model_exchange).
    """

    def __init__(
        self,
        fmu: str | Path | None = None,
        params: ParamSource = None,
        tolerance: float = 1e-8,
        instance_name: str = "dea",
        fmi: int | None = None,
        interface: str = "cs",
        **overrides: Any,
    ) -> None:
        if interface not in INTERFACES:
            raise ValueError(f"interface = {interface!r}: expected one of {', '.join(INTERFACES)}")
        self.fmu_path = fmu_path(fmu, POSITION_MODEL, fmi)
        self.interface = interface
        self.tolerance = tolerance
        self._instance: CoSimInstance | None = None
        if interface == "cs":
            self._instance = CoSimInstance(self.fmu_path, instance_name)
            self.model_description = self._instance.model_description
            self.variables = self._instance.variables
        else:
            self.model_description = read_model_description(str(self.fmu_path))
            if self.model_description.modelExchange is None:
                raise ValueError(f"{self.fmu_path} has no Model Exchange interface")
            self.variables = variables_of(self.model_description)
        self.fmi_version = int(self.model_description.fmiVersion.split(".")[0])
        self.outputs = tuple(n for n, v in self.variables.items() if v.causality == "output" and v.type == "Real")
        self.counters = tuple(n for n, v in self.variables.items() if v.causality == "output" and v.type == "Integer")
        self.params: dict[str, Any] = {}
        self.set_params(load_parameters(params))
        self.set_params(overrides)
        self._used = False
        self.runs = 0
        self._last_warnings: list[str] = []

    # -- running -------------------------------------------------------------

    @property
    def messages(self) -> list[tuple[int, str, str]]:
        """What the FMU logged in this instance: (status, category, message)."""
        return self._instance.messages if self._instance is not None else []

    def warnings(self) -> list[str]:
        """The warnings the FMU logged in the last run."""
        return list(self._last_warnings)

    def prepare(self, motion: MotionProfile, voltage: VoltageProfile | None = None, dt: float = 0.01,
                t_end: float | None = None, grid: np.ndarray | None = None) -> "PreparedInputs":
        """What a run feeds the FMU along the profiles, computed once: the
        communication grid of step dt (every profile breakpoint added) or the
        given grid, each step's inputs, and the input columns of the result.
        run_prepared runs it as often as wanted (a fit simulates the same
        measurement thousands of times with other constants)."""
        voltage = voltage or VoltageProfile(0.0)
        t0 = motion.t_start
        if t_end is None:
            t_end = max(motion.end_time, max(voltage.breakpoints(), default=t0))
        breaks = motion.breakpoints() + voltage.breakpoints()
        if grid is None:
            grid = communication_grid(t0, t_end, dt, breaks)
        else:
            grid = np.asarray(grid, dtype=float)
            dt = float(np.min(np.diff(grid)))
        eval_t = evaluation_times(grid, breaks, dt)
        steps = step_inputs(motion, voltage, eval_t[:-1])
        return PreparedInputs(motion, voltage, grid, eval_t, steps, input_columns(motion, voltage, grid, steps))

    def run(
        self,
        motion: MotionProfile,
        voltage: VoltageProfile | None = None,
        dt: float = 0.01,
        t_end: float | None = None,
        outputs: Iterable[str] | None = None,
        progress: bool = False,
        tolerance: float | None = None,
        grid: np.ndarray | None = None,
    ) -> Result:
        """Runs the FMU along the profiles on a communication grid of step dt
        (every profile breakpoint added), or on the given grid."""
        return self.run_prepared(self.prepare(motion, voltage, dt, t_end, grid), outputs, progress, tolerance)

    def run_prepared(self, prepared: "PreparedInputs", outputs: Iterable[str] | None = None, progress: bool = False,
                     tolerance: float | None = None) -> Result:
        """Runs the FMU on inputs `prepare` computed (see run)."""
        out_names = tuple(outputs) if outputs is not None else self.outputs
        for n in out_names:
            if n not in self.variables or self.variables[n].causality != "output":
                raise ValueError(f"unknown output {n!r}; outputs are {', '.join(self.outputs)}")
        tol = tolerance or self.tolerance
        motion, voltage, grid, steps = prepared.motion, prepared.voltage, prepared.grid, prepared.steps
        table = np.empty((len(grid), 5 + len(out_names)))
        table[:, :5] = prepared.columns
        if self.interface == "me":
            table[:, 5:] = self._run_model_exchange(motion, voltage, grid, prepared.eval_t, steps, out_names, tol)
        else:
            table[:, 5:] = self._run_co_simulation(motion, voltage, grid, steps, out_names, tol, progress)
        self.runs += 1
        names = ("time",) + INPUTS + out_names
        data = np.rec.fromarrays(table.T, names=list(names))
        units = {"time": "s"} | {n: self.variables[n].unit for n in INPUTS + out_names}
        return Result(np.asarray(data), units, {"tolerance": tol, "params": dict(self.params),
                                                 "warnings": self.warnings(), "fmi": self.fmi_version,
                                                 "interface": self.interface})

    def _run_co_simulation(self, motion: MotionProfile, voltage: VoltageProfile, grid: np.ndarray,
                           steps: np.ndarray, out_names: tuple[str, ...], tol: float, progress: bool) -> np.ndarray:
        """The outputs at every grid point, stepping the FMU with steps[k] over [grid[k], grid[k + 1]]."""
        inst = self._instance
        assert inst is not None
        inst.messages.clear()
        if self._used:
            inst.reset()
        self._used = True
        # before t0 the platform rests at the profile's start and the source
        # gives its initial level: the first step then applies state(t0), so a
        # jump or a voltage switch at t0 is a real step
        inst.initialize(tol, float(grid[0]), self.params,
                        dict(zip(INPUTS, (voltage.initial, motion.x_start, 0.0, 0.0))))
        get_outputs = inst.reals_getter(out_names)
        outputs = np.empty((len(grid), len(out_names)))
        outputs[0] = get_outputs()
        run_steps = inst.step_loop(INPUTS, out_names)
        ts, hs = grid[:-1].tolist(), np.diff(grid).tolist()
        # one call for the whole run, or chunks of it for the progress bar
        chunk = 2000 if progress else len(hs)
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=len(hs), unit="step", leave=False, mininterval=0.5, disable=None)
        try:
            for k0 in range(0, len(hs), chunk):
                k1 = min(k0 + chunk, len(hs))
                run_steps(ts[k0:k1], hs[k0:k1], steps[k0:k1], outputs[k0 + 1:k1 + 1])
                if bar is not None:
                    bar.update(k1 - k0)
        finally:
            if bar is not None:
                bar.close()
            self._last_warnings = [m for s, _, m in inst.messages if s == 1]
        return outputs

    def _run_model_exchange(self, motion: MotionProfile, voltage: VoltageProfile, grid: np.ndarray,
                            eval_t: np.ndarray, steps: np.ndarray, out_names: tuple[str, ...],
                            tol: float) -> np.ndarray:
        """The ME interface under deasim's ME master (fmpy's CVODE): the inputs
        set at each communication point as a Co-Simulation run sets them, an
        event where a profile has a breakpoint."""
        from deasim.runtime.model_exchange import InputPoint, run_model_exchange

        breaks = set(motion.breakpoints() + voltage.breakpoints())

        def inputs_at(k: int) -> InputPoint:
            return InputPoint(tuple(float(u) for u in steps[k]), event=float(eval_t[k]) in breaks)

        outputs, self._last_warnings = run_model_exchange(
            self.fmu_path, self.params, tol, grid, INPUTS, (voltage.initial, motion.x_start, 0.0, 0.0), inputs_at,
            out_names)
        return outputs

    def input_table(self, motion: MotionProfile, voltage: VoltageProfile | None = None, dt: float = 0.01,
                    t_end: float | None = None) -> np.ndarray:
        """The inputs a run feeds, as a signal table for any FMI master (fmpy's
        `simulate_fmu(input=...)`, a cross-check _in.csv): one row per
        communication point, and two rows (before, after) at each breakpoint, so
        that a master that applies right-hand values at repeated times feeds
        exactly what Actuator.run feeds."""
        voltage = voltage or VoltageProfile(0.0)
        t0 = motion.t_start
        if t_end is None:
            t_end = max(motion.end_time, max(voltage.breakpoints(), default=t0))
        breaks = motion.breakpoints() + voltage.breakpoints()
        grid = communication_grid(t0, t_end, dt, breaks)
        eval_t = evaluation_times(grid, breaks, dt)
        # before t0: at rest at the start, initial voltage (what run() initialises with)
        rows = [(t0, voltage.initial, motion.x_start, 0.0, 0.0)]
        for t, te in zip(map(float, grid), map(float, eval_t)):
            if te in breaks and te > t0:
                # a repeated time marks the discontinuity: before, then after
                rows.append((te, voltage.value_before(te), *motion.state_before(te)))
                rows.append((te, voltage.value(te), *motion.state(te)))
            else:
                rows.append((t, voltage.value(te), *motion.state(te)))
        return np.array(rows, dtype=[("time", float)] + [(n, float) for n in INPUTS])

    def solver_stats(self) -> dict[str, int]:
        """CVODE's counters (steps, RHS and Jacobian evaluations, restarts) of
        the last run (Co-Simulation; on Model Exchange the solver is fmpy's)."""
        if self._instance is None:
            return {}
        values = self._instance.get_integers(self.counters)
        return {n.split(".", 1)[1]: int(v) for n, v in zip(self.counters, values)}

    def close(self) -> None:
        if self._instance is not None:
            self._instance.free()
            self._instance = None

    def __enter__(self) -> "Actuator":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def step_inputs(motion: MotionProfile, voltage: VoltageProfile, eval_t: np.ndarray) -> np.ndarray:
    """(V_B, x, v, a) set for each communication step, the profiles at its evaluation time."""
    steps = np.empty((len(eval_t), 4))
    steps[:, 0] = voltage.values(eval_t)
    steps[:, 1:] = motion.states(eval_t)
    return steps


def input_columns(motion: MotionProfile, voltage: VoltageProfile, grid: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """time, V_B, x, v, a as a run reports them at each grid point: the
    initial rest before the first step, then each step's trajectory
    x + v h + a h^2 / 2 at its end (every interface alike)."""
    cols = np.empty((len(grid), 5))
    cols[:, 0] = grid
    cols[0, 1:] = (voltage.initial, motion.x_start, 0.0, 0.0)
    h = np.diff(grid)
    V, x, v, a = steps.T
    cols[1:, 1] = V
    cols[1:, 2] = x + h * (v + 0.5 * a * h)
    cols[1:, 3] = v + a * h
    cols[1:, 4] = a
    return cols
