"""One FMU instance of ConstantForceDEA, driven step by step through fmpy."""

from __future__ import annotations

import ctypes
import difflib
import json
import math
import shutil
import weakref
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Iterator, Mapping, Sequence

import numpy as np
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

from deasim.paths import default_fmu_path
from deasim.profiles import MotionProfile, VoltageProfile, communication_grid, evaluation_times

INPUTS = ("V_B", "x", "v", "a")
STATUS_LABELS = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")

ParamSource = Mapping[str, Any] | str | Path | None


class FMUError(RuntimeError):
    """The FMU refused a call; `messages` holds what it logged about it."""

    def __init__(self, function: str, status: int, messages: Sequence[str]) -> None:
        self.function = function
        self.status = status
        self.messages = list(messages)
        label = STATUS_LABELS[status] if 0 <= status < len(STATUS_LABELS) else str(status)
        detail = "; ".join(self.messages) if self.messages else "no message"
        super().__init__(f"{function} returned {label}: {detail}")


@dataclass(frozen=True)
class Variable:
    name: str
    vr: int
    type: str  # "Real", "Integer" or "Boolean"
    causality: str
    unit: str
    start: Any
    description: str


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


def load_parameters(source: ParamSource) -> dict[str, Any]:
    """Parameters from a dict, or a JSON file in the form of parameters.json
    (a "values" object) or a flat object of name: value."""
    if source is None:
        return {}
    if isinstance(source, (str, Path)):
        path = Path(source)
        try:
            doc = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise ValueError(f"cannot read parameters from {path}: {exc}") from exc
        source = doc.get("values", doc) if isinstance(doc, dict) else doc
        if not isinstance(source, dict):
            raise ValueError(f"{path}: expected a JSON object (with a 'values' object)")
    return dict(source)


class Actuator:
    """One instance of the FMU, reusable across runs (fmi2Reset between them).

    Parameters are named as in the FMU contract: ``Actuator(params="p.json",
    **{"frame.enabled": False})``.
    """

    def __init__(
        self,
        fmu: str | Path | None = None,
        params: ParamSource = None,
        tolerance: float = 1e-8,
        instance_name: str = "dea",
        **overrides: Any,
    ) -> None:
        self.fmu_path = Path(fmu) if fmu else default_fmu_path()
        if not self.fmu_path.exists():
            raise FileNotFoundError(f"{self.fmu_path} does not exist: run ./build.sh first")
        self.tolerance = tolerance
        self.model_description = read_model_description(str(self.fmu_path))
        self.variables: dict[str, Variable] = {}
        for v in self.model_description.modelVariables:
            unit = v.unit or (v.declaredType.unit if v.declaredType is not None else "") or ""
            self.variables[v.name] = Variable(v.name, v.valueReference, v.type, v.causality, unit,
                                              v.start, v.description or "")
        self.outputs = tuple(n for n, v in self.variables.items() if v.causality == "output" and v.type == "Real")
        self.counters = tuple(n for n, v in self.variables.items() if v.causality == "output" and v.type == "Integer")
        self.params: dict[str, Any] = {}
        self.set_params(load_parameters(params))
        self.set_params(overrides)

        self._unzipdir = extract(str(self.fmu_path))
        self._cleanup = weakref.finalize(self, shutil.rmtree, self._unzipdir, True)
        self.messages: list[tuple[int, str, str]] = []
        self._callbacks = fmi2CallbackFunctions()
        self._logger = fmi2CallbackLoggerTYPE(self._log)
        self._callbacks.logger = self._logger
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self._slave = FMU2Slave(guid=self.model_description.guid, unzipDirectory=self._unzipdir,
                                modelIdentifier=self.model_description.coSimulation.modelIdentifier,
                                instanceName=instance_name)
        self._slave.instantiate(callbacks=self._callbacks, loggingOn=False)
        self._used = False
        self.runs = 0

    # -- parameters ----------------------------------------------------------

    def parameter_names(self) -> list[str]:
        return [n for n, v in self.variables.items() if v.causality == "parameter"]

    def set_params(self, values: Mapping[str, Any]) -> None:
        """Sets parameters by their contract names; unknown names are refused
        with the closest known ones."""
        for name, value in values.items():
            var = self.variables.get(name)
            if var is None or var.causality != "parameter":
                close = difflib.get_close_matches(name, self.parameter_names(), n=3)
                hint = f" (did you mean {', '.join(close)}?)" if close else ""
                raise ValueError(f"unknown parameter {name!r}{hint}")
            self.params[name] = _coerce(var, value)

    @contextmanager
    def overridden(self, values: Mapping[str, Any]) -> Iterator["Actuator"]:
        """Parameters changed for the runs inside the `with` block only; the
        previous values come back afterwards, also after an exception:

        >>> with act.overridden({"frame.enabled": False}):
        ...     film_only = act.run(motion)
        """
        saved = dict(self.params)
        try:
            self.set_params(values)
            yield self
        finally:
            self.params = saved

    def parameter_value(self, name: str) -> Any:
        """The value a run uses: the one set, or the FMU's default."""
        if name in self.params:
            return self.params[name]
        var = self.variables[name]
        return _coerce(var, var.start)

    # -- running -------------------------------------------------------------

    def _log(self, env: Any, instance: bytes, status: int, category: bytes, message: bytes) -> None:
        self.messages.append((status, category.decode(errors="replace"), message.decode(errors="replace")))

    def _call(self, function: str, *args: Any) -> int:
        """Calls an fmi2 function; raises FMUError (with the FMU's log) above Warning."""
        mark = len(self.messages)
        try:
            return getattr(self._slave, function)(*args)
        except FMICallException as exc:
            msgs = [m for s, _, m in self.messages[mark:] if s >= 2] or [m for _, _, m in self.messages[mark:]]
            raise FMUError(function, exc.status, msgs) from None

    def warnings(self) -> list[str]:
        return [m for s, _, m in self.messages if s == 1]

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
        out_names = tuple(outputs) if outputs is not None else self.outputs
        for n in out_names:
            if n not in self.variables or self.variables[n].causality != "output":
                raise ValueError(f"unknown output {n!r}; outputs are {', '.join(self.outputs)}")

        self.messages.clear()
        if self._used:
            self._call("reset")
        self._used = True
        self._call("setupExperiment", tolerance or self.tolerance, float(grid[0]))
        self._apply_params()
        self._call("enterInitializationMode")
        # before t0 the platform rests at the profile's start and the source
        # gives its initial level: the first step then applies state(t0), so a
        # jump or a voltage switch at t0 is a real step
        x, v, a = motion.x_start, 0.0, 0.0
        in_vr = (ctypes.c_uint * 4)(*(self.variables[n].vr for n in INPUTS))
        in_val = (ctypes.c_double * 4)(voltage.initial, x, v, a)
        self._call("fmi2SetReal", self._slave.component, in_vr, 4, in_val)
        self._call("exitInitializationMode")

        n_out = len(out_names)
        out_vr = (ctypes.c_uint * n_out)(*(self.variables[n].vr for n in out_names))
        out_val = (ctypes.c_double * n_out)()
        names = ("time",) + INPUTS + out_names
        table = np.empty((len(grid), len(names)))
        self._call("fmi2GetReal", self._slave.component, out_vr, n_out, out_val)
        table[0, :5] = (grid[0], voltage.initial, x, v, a)
        table[0, 5:] = out_val

        steps = range(len(grid) - 1)
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=len(grid) - 1, unit="step", leave=False, mininterval=0.5, disable=None)
        component = self._slave.component
        do_step = self._slave.fmi2DoStep
        try:
            for k in steps:
                t, h = float(grid[k]), float(grid[k + 1] - grid[k])
                x, v, a = motion.state(float(eval_t[k]))
                V = voltage.value(float(eval_t[k]))
                in_val[0], in_val[1], in_val[2], in_val[3] = V, x, v, a
                self._call("fmi2SetReal", component, in_vr, 4, in_val)
                try:
                    do_step(component, t, h, 1)
                except FMICallException as exc:
                    msgs = [m for s, _, m in self.messages if s >= 2]
                    raise FMUError("fmi2DoStep", exc.status, msgs[-3:]) from None
                self._call("fmi2GetReal", component, out_vr, n_out, out_val)
                t1 = float(grid[k + 1])
                table[k + 1, :5] = (t1, V, x + h * (v + 0.5 * a * h), v + a * h, a)
                table[k + 1, 5:] = out_val
                if bar is not None and k % 200 == 0:
                    bar.update(min(200, len(grid) - 1 - bar.n))
        finally:
            if bar is not None:
                bar.close()
        self.runs += 1
        data = np.rec.fromarrays(table.T, names=list(names))
        units = {"time": "s"} | {n: self.variables[n].unit for n in INPUTS + out_names}
        return Result(np.asarray(data), units, {"tolerance": tolerance or self.tolerance,
                                                 "params": dict(self.params), "warnings": self.warnings()})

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
        """CVODE's counters (steps, RHS and Jacobian evaluations, restarts) of the last run."""
        values = self._call("getInteger", [self.variables[n].vr for n in self.counters])
        return {n.split(".", 1)[1]: int(v) for n, v in zip(self.counters, values)}

    def _apply_params(self) -> None:
        by_type: dict[str, tuple[list[int], list[Any]]] = {"Real": ([], []), "Integer": ([], []), "Boolean": ([], [])}
        for name, value in self.params.items():
            var = self.variables[name]
            by_type[var.type][0].append(var.vr)
            by_type[var.type][1].append(value)
        for typ, (vrs, vals) in by_type.items():
            if vrs:
                self._call(f"set{typ}", vrs, vals)

    def close(self) -> None:
        if getattr(self, "_slave", None) is not None:
            try:
                self._slave.freeInstance()
            finally:
                self._slave = None
                self._cleanup()

    def __enter__(self) -> "Actuator":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _coerce(var: Variable, value: Any) -> Any:
    """A parameter value of the variable's type, or a readable ValueError."""
    try:
        if var.type == "Boolean":
            if isinstance(value, str):
                low = value.strip().lower()
                if low not in ("true", "false", "1", "0"):
                    raise ValueError
                return low in ("true", "1")
            if value not in (True, False, 0, 1):
                raise ValueError
            return bool(value)
        if var.type == "Integer":
            f = float(value)
            if not f.is_integer():
                raise ValueError
            return int(f)
        f = float(value)
        if math.isnan(f):
            return f  # let the FMU refuse it with its own message
        return f
    except (TypeError, ValueError):
        raise ValueError(f"parameter {var.name} = {value!r} is not a valid {var.type}") from None
