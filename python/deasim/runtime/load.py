"""The actuator driving a load: ConstantForceDEA_Load, the platform a state
of the FMU, driven by the source voltage V_B and an external force F_ext.

    with LoadActuator(**{"load.k": 100.0, "load.x0": 0.033}) as act:
        res = act.run(2.0, voltage=VoltageProfile(0.0).set(0.5, 6000.0))
        print(res["x"][-1])

or step by step, for a controller in the loop:

    with LoadActuator() as act:
        loop = act.start(tolerance=1e-8)
        for k in range(1000):
            out = loop.step(1e-3, V_B=..., F_ext=...)   # the outputs at the step's end
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from deasim.runtime.actuator import Result
from deasim.runtime.fmu import CoSimInstance
from deasim.runtime.parameters import ParameterSet, ParamSource, load_parameters
from deasim.runtime.profiles import VoltageProfile, communication_grid, evaluation_times
from deasim.runtime.resources import LOAD_MODEL, fmu_path

INPUTS = ("V_B", "F_ext")


class ForceProfile(VoltageProfile):
    """A piecewise-constant external force (N): ``ForceProfile(0.0).set(1.0, 0.5)``."""


Held = VoltageProfile | Callable[[float], float] | float | None


def _as_function(p: Held) -> tuple[Callable[[float], float], list[float], float]:
    """value(t), breakpoints and the value before the start, of a profile, a function or a constant."""
    if p is None:
        return (lambda t: 0.0), [], 0.0
    if isinstance(p, (int, float)):
        c = float(p)
        return (lambda t: c), [], c
    if isinstance(p, VoltageProfile):
        return p.value, p.breakpoints(), p.initial
    return p, [], float(p(0.0))


class LoadActuator(ParameterSet):
    """One instance of ConstantForceDEA_Load (FMI 2 or 3 Co-Simulation),
    reusable across runs.  Parameters as in the contract: the film's and
    the frame's, x_start, load.* and stop.*."""

    def __init__(self, fmu: str | Path | None = None, params: ParamSource = None, tolerance: float = 1e-8,
                 instance_name: str = "dea-load", fmi: int | None = None, **overrides: Any) -> None:
        self.fmu_path = fmu_path(fmu, LOAD_MODEL, fmi)
        self.tolerance = tolerance
        self._instance: CoSimInstance | None = CoSimInstance(self.fmu_path, instance_name)
        self.model_description = self._instance.model_description
        self.variables = self._instance.variables
        self.fmi_version = self._instance.fmi_version
        self.outputs = tuple(n for n, v in self.variables.items() if v.causality == "output" and v.type == "Real")
        self.params: dict[str, Any] = {}
        self.set_params(load_parameters(params))
        self.set_params(overrides)
        self._used = False

    @property
    def messages(self) -> list[tuple[int, str, str]]:
        return self._instance.messages if self._instance is not None else []

    def warnings(self) -> list[str]:
        return [m for s, _, m in self.messages if s == 1]

    def start(self, t0: float = 0.0, V_B: float = 0.0, F_ext: float = 0.0, tolerance: float | None = None,
              outputs: Iterable[str] | None = None) -> "LoadLoop":
        """Initialises a run at t0 with these inputs and returns its step loop."""
        inst = self._require()
        out_names = self._check_outputs(outputs)
        inst.messages.clear()
        if self._used:
            inst.reset()
        self._used = True
        inst.initialize(tolerance or self.tolerance, t0, self.params, {"V_B": V_B, "F_ext": F_ext})
        return LoadLoop(inst, t0, out_names)

    def run(self, t_end: float, voltage: Held = None, force: Held = None, dt: float = 0.001, t_start: float = 0.0,
            outputs: Iterable[str] | None = None, tolerance: float | None = None) -> Result:
        """A run to t_end on a grid of step dt (every breakpoint of the
        profiles on it): V_B and F_ext as profiles (VoltageProfile,
        ForceProfile), functions of time (sampled at each step's start and
        held over it) or constants."""
        V, v_breaks, V0 = _as_function(voltage)
        F, f_breaks, F0 = _as_function(force)
        breaks = [b for b in v_breaks + f_breaks if t_start < b < t_end]
        grid = communication_grid(t_start, t_end, dt, breaks)
        eval_t = evaluation_times(grid, breaks, dt)
        loop = self.start(t_start, V0, F0, tolerance, outputs)
        table = np.empty((len(grid), 3 + len(loop.output_names)))
        table[0, :3] = (grid[0], V0, F0)
        table[0, 3:] = loop.outputs()
        for k in range(len(grid) - 1):
            te = float(eval_t[k])
            u = (V(te), F(te))
            table[k + 1, :3] = (grid[k + 1], *u)
            table[k + 1, 3:] = loop.step(float(grid[k + 1] - grid[k]), *u)
        names = ("time",) + INPUTS + loop.output_names
        data = np.rec.fromarrays(table.T, names=list(names))
        units = {"time": "s"} | {n: self.variables[n].unit for n in INPUTS + loop.output_names}
        return Result(np.asarray(data), units, {"tolerance": tolerance or self.tolerance, "params": dict(self.params),
                                                 "warnings": self.warnings(), "fmi": self.fmi_version})

    def _check_outputs(self, outputs: Iterable[str] | None) -> tuple[str, ...]:
        names = tuple(outputs) if outputs is not None else self.outputs
        for n in names:
            if n not in self.variables or self.variables[n].causality != "output":
                raise ValueError(f"unknown output {n!r}; outputs are {', '.join(self.outputs)}")
        return names

    def _require(self) -> CoSimInstance:
        if self._instance is None:
            raise RuntimeError("the LoadActuator is closed")
        return self._instance

    def close(self) -> None:
        if self._instance is not None:
            self._instance.free()
            self._instance = None

    def __enter__(self) -> "LoadActuator":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@dataclass
class LoadLoop:
    """A run in progress: each `step` sets V_B and F_ext, advances by h and
    returns the outputs at the step's end (a reused array, in the order of
    `output_names`)."""

    instance: CoSimInstance
    t: float
    output_names: tuple[str, ...]

    def __post_init__(self) -> None:
        self._set = self.instance.reals_setter(INPUTS)
        self._get = self.instance.reals_getter(self.output_names)
        self._index = {n: i for i, n in enumerate(self.output_names)}

    def outputs(self) -> Sequence[float]:
        return self._get()

    def value(self, name: str) -> float:
        return float(self._get()[self._index[name]])

    def step(self, h: float, V_B: float, F_ext: float = 0.0) -> Sequence[float]:
        self._set((V_B, F_ext))
        self.instance.do_step(self.t, h)  # FMUError with the FMU's messages if refused
        self.t += h
        return self._get()
