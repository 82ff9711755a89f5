"""One Co-Simulation instance of an FMU, FMI 2.0 or 3.0, addressed by
variable names: what Actuator and LoadActuator drive.

The step loop of a run (`step_loop`) calls the FMU's C functions directly,
through the ctypes prototypes fmpy declares, on buffers allocated once: one
SetReal, DoStep and GetReal per communication step, nothing allocated and
no Python wrapper between them.
"""

from __future__ import annotations

import ctypes
import shutil
import weakref
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException

STATUS_LABELS = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")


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
    type: str  # "Real", "Integer" or "Boolean" (FMI 3's Float64, Int32, Boolean mapped to these)
    causality: str
    unit: str
    start: Any
    description: str


_TYPE_NAMES = {"Float64": "Real", "Int32": "Integer", "Real": "Real", "Integer": "Integer", "Boolean": "Boolean"}


@dataclass(frozen=True)
class StepResult:
    """What a doStep reported: FMI 3's early return (the time reached) or a full step."""

    early_return: bool = False
    last_successful_time: float = float("nan")


def start_up(call: Callable[..., Any], fmi_version: int, tolerance: float, start_time: float,
             set_parameters: Callable[[], None], set_inputs: Callable[[], None]) -> None:
    """FMI's start-up, written once for both versions and both interfaces:
    FMI 2.0 sets up the experiment first (fmi2SetupExperiment, FMI 2.0.4
    section 2.1.6), then the parameters, then enters initialisation; FMI 3.0
    sets the parameters in Instantiated and gives the tolerance and start time
    to fmi3EnterInitializationMode (FMI 3.0, section 2.3, state Instantiated).  The initial
    inputs are set in Initialization Mode, then it is left.  call(name, *args)
    calls fmpy's method of that name (raising on a refused call)."""
    if fmi_version == 2:
        call("setupExperiment", tolerance, start_time)
        set_parameters()
        call("enterInitializationMode")
    else:
        set_parameters()
        call("enterInitializationMode", tolerance, start_time)
    set_inputs()
    call("exitInitializationMode")


STEP_LOOP_ENV = "DEASIM_STEP_LOOP"  # "python": the Python loop even where libdeafilm is there


def native_step_loop() -> Any:
    """libdeafilm's deasim_step_loop, or None where the library is missing
    or $DEASIM_STEP_LOOP is "python" (the Python loop then runs, with the
    same calls and results)."""
    import os

    if os.environ.get(STEP_LOOP_ENV) == "python":
        return None
    try:
        from deasim.runtime.native import library

        return library().deasim_step_loop
    except Exception:  # noqa: BLE001 (a missing or foreign library: the Python loop)
        return None


def fmi2_callbacks(logger: Callable[..., None]) -> Any:
    """FMI 2's callback struct with fmpy's allocator and a logger
    (fmi2CallbackLogger's signature: env, instance, status, category,
    message); the caller keeps it alive as long as the instance."""
    from fmpy import calloc, free
    from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                           fmi2CallbackLoggerTYPE)

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    return callbacks


class CoSimInstance:
    """A Co-Simulation instance of the FMU at `path` (its FMI version read
    from its model description), reusable across runs (`reset`)."""

    def __init__(self, path: Path, instance_name: str = "dea", early_return_allowed: bool = False) -> None:
        self.path = path
        self.model_description = read_model_description(str(path))
        self.fmi_version = int(self.model_description.fmiVersion.split(".")[0])
        if self.model_description.coSimulation is None:
            raise ValueError(f"{path} has no Co-Simulation interface")
        self.variables = variables_of(self.model_description)
        self.messages: list[tuple[int, str, str]] = []
        self._unzipdir = extract(str(path))
        self._cleanup = weakref.finalize(self, shutil.rmtree, self._unzipdir, True)
        ident = self.model_description.coSimulation.modelIdentifier
        guid = self.model_description.guid if self.fmi_version == 2 else self.model_description.instantiationToken
        if self.fmi_version == 2:
            from fmpy.fmi2 import FMU2Slave

            self._callbacks = fmi2_callbacks(self._log2)
            self._fmu = FMU2Slave(guid=guid, unzipDirectory=self._unzipdir, modelIdentifier=ident,
                                  instanceName=instance_name)
            self._fmu.instantiate(callbacks=self._callbacks, loggingOn=False)
            self._set_real, self._get_real = self._fmu.fmi2SetReal, self._fmu.fmi2GetReal
        else:
            from fmpy.fmi3 import FMU3Slave

            self._fmu = FMU3Slave(guid=guid, unzipDirectory=self._unzipdir, modelIdentifier=ident,
                                  instanceName=instance_name)
            self._fmu.instantiate(loggingOn=False, earlyReturnAllowed=early_return_allowed, logMessage=self._log3)
            self._set_real, self._get_real = self._fmu.fmi3SetFloat64, self._fmu.fmi3GetFloat64
        self._dostep_out = (ctypes.c_bool(), ctypes.c_bool(), ctypes.c_bool(), ctypes.c_double())

    def _binary(self) -> Path:
        """The FMU's binary for this platform in the unzipped FMU (loaded
        already: a second CDLL on it shares the handle)."""
        import fmpy

        platform = fmpy.platform if self.fmi_version == 2 else fmpy.platform_tuple
        ident = self.model_description.coSimulation.modelIdentifier
        return Path(self._unzipdir) / "binaries" / platform / (ident + fmpy.sharedLibraryExtension)

    # -- logging and calls ----------------------------------------------------

    def _log2(self, env: Any, instance: bytes, status: int, category: bytes, message: bytes) -> None:
        self._log3(env, status, category, message)

    def _log3(self, env: Any, status: int, category: bytes, message: bytes) -> None:
        self.messages.append((status, category.decode(errors="replace"), message.decode(errors="replace")))

    def errors_since(self, mark: int) -> list[str]:
        msgs = self.messages[mark:]
        return [m for s, _, m in msgs if s >= 2] or [m for _, _, m in msgs]

    def call(self, function: str, *args: Any) -> Any:
        """Calls a method of fmpy's FMU object; raises FMUError (with the FMU's log) above Warning."""
        mark = len(self.messages)
        try:
            return getattr(self._fmu, function)(*args)
        except FMICallException as exc:
            raise FMUError(function, exc.status, self.errors_since(mark)) from None

    # -- the life cycle, version-neutral --------------------------------------

    def reset(self) -> None:
        self.call("reset")

    def initialize(self, tolerance: float, start_time: float, params: dict[str, Any],
                   inputs: dict[str, float]) -> None:
        """Sets up the experiment, the parameters and the initial inputs, and
        leaves initialization mode (start_up)."""
        start_up(self.call, self.fmi_version, tolerance, start_time, lambda: self.set_values(params),
                 lambda: self.set_values(inputs))

    def set_values(self, values: dict[str, Any]) -> None:
        by_type: dict[str, tuple[list[int], list[Any]]] = {"Real": ([], []), "Integer": ([], []), "Boolean": ([], [])}
        for name, value in values.items():
            var = self.variables[name]
            by_type[var.type][0].append(var.vr)
            by_type[var.type][1].append(value)
        setters = {2: {"Real": "setReal", "Integer": "setInteger", "Boolean": "setBoolean"},
                   3: {"Real": "setFloat64", "Integer": "setInt32", "Boolean": "setBoolean"}}[self.fmi_version]
        for typ, (vrs, vals) in by_type.items():
            if vrs:
                self.call(setters[typ], vrs, vals)

    def get_integers(self, names: Sequence[str]) -> list[int]:
        vrs = [self.variables[n].vr for n in names]
        return list(self.call("getInteger" if self.fmi_version == 2 else "getInt32", vrs))

    def reals_setter(self, names: Sequence[str]) -> Callable[[Sequence[float]], None]:
        """A function that sets these Real inputs to the values given, in order."""
        n = len(names)
        vr = (ctypes.c_uint * n)(*(self.variables[k].vr for k in names))
        val = (ctypes.c_double * n)()
        component, fn = self._fmu.component, self._set_real
        args = (component, vr, n, val) if self.fmi_version == 2 else (component, vr, n, val, n)
        errors = self.errors_since
        label = "fmi2SetReal" if self.fmi_version == 2 else "fmi3SetFloat64"

        def set_reals(values: Sequence[float]) -> None:
            val[:] = values
            mark = len(self.messages)
            try:
                fn(*args)
            except FMICallException as exc:
                raise FMUError(label, exc.status, errors(mark)) from None

        return set_reals

    def reals_getter(self, names: Sequence[str]) -> Callable[[], Any]:
        """A function that returns these Real outputs (a ctypes array, reused)."""
        n = len(names)
        vr = (ctypes.c_uint * n)(*(self.variables[k].vr for k in names))
        val = (ctypes.c_double * n)()
        component, fn = self._fmu.component, self._get_real
        args = (component, vr, n, val) if self.fmi_version == 2 else (component, vr, n, val, n)

        def get_reals() -> Any:
            fn(*args)
            return val

        return get_reals

    def step_loop(self, input_names: Sequence[str],
                  output_names: Sequence[str]) -> Callable[[Sequence[float], Sequence[float], Any, Any], None]:
        """The inner loop of a run, as one function: for each step k, set the
        inputs to inputs[k], step from ts[k] by hs[k] and read the outputs
        into outputs[k] (float64 arrays, one row per step).  The FMU's C
        functions are called directly on the rows' own memory, without fmpy's
        Python wrappers and without ctypes converting arguments (a second
        handle on the loaded library, every argument a ctypes object made
        once): the Python work per step is a few constant operations, and
        nothing is copied or allocated.  FMUError as do_step."""
        lib = ctypes.CDLL(str(self._binary()))  # the loaded library again, without fmpy's argtypes: no conversions
        v2 = self.fmi_version == 2
        names = ("fmi2SetReal", "fmi2DoStep", "fmi2GetReal") if v2 else ("fmi3SetFloat64", "fmi3DoStep",
                                                                         "fmi3GetFloat64")
        c_set, c_step, c_get = (getattr(lib, n) for n in names)
        n_in, n_out = len(input_names), len(output_names)
        in_vr = (ctypes.c_uint * n_in)(*(self.variables[k].vr for k in input_names))
        out_vr = (ctypes.c_uint * n_out)(*(self.variables[k].vr for k in output_names))
        n_in_c, n_out_c = ctypes.c_size_t(n_in), ctypes.c_size_t(n_out)
        component = ctypes.c_void_p(self._fmu.component)
        t_c, h_c = ctypes.c_double(), ctypes.c_double()
        if v2:
            step_args: tuple[Any, ...] = (component, t_c, h_c, ctypes.c_int(1))
        else:
            step_args = (component, t_c, h_c, ctypes.c_bool(True), *(ctypes.byref(v) for v in self._dostep_out))
        messages = self.messages
        errors_since = self.errors_since
        native = native_step_loop()
        if native is not None:  # the rows stepped in C (libdeafilm's deasim_step_loop)
            addr = [ctypes.cast(f, ctypes.c_void_p) for f in (c_set, c_step, c_get)]
            status, which = ctypes.c_int(), ctypes.c_int()

            def steps(ts: Sequence[float], hs: Sequence[float], inputs: Any, target: Any, mark: int) -> None:
                t_arr = np.ascontiguousarray(ts, dtype=np.float64)
                h_arr = np.ascontiguousarray(hs, dtype=np.float64)
                done = native(self.fmi_version, addr[0], addr[1], addr[2], component, ctypes.cast(in_vr, ctypes.c_void_p),
                              n_in, ctypes.cast(out_vr, ctypes.c_void_p), n_out, h_arr.size, t_arr.ctypes.data,
                              h_arr.ctypes.data, inputs.ctypes.data, target.ctypes.data, ctypes.byref(status),
                              ctypes.byref(which))
                if done < h_arr.size:
                    raise FMUError(names[which.value], status.value, errors_since(mark)[-3:])
        else:  # the same calls from Python

            def steps(ts: Sequence[float], hs: Sequence[float], inputs: Any, target: Any, mark: int) -> None:
                in_base, out_base = inputs.ctypes.data, target.ctypes.data
                in_row, out_row = 8 * n_in, 8 * n_out
                for k in range(len(hs)):
                    values = ctypes.c_void_p(in_base + k * in_row)
                    status = c_set(component, in_vr, n_in_c, values) if v2 else c_set(component, in_vr, n_in_c,
                                                                                    values, n_in_c)
                    if status > 1:
                        raise FMUError(names[0], status, errors_since(mark)[-3:])
                    t_c.value, h_c.value = ts[k], hs[k]
                    status = c_step(*step_args)
                    if status > 1:
                        raise FMUError(names[1], status, errors_since(mark)[-3:])
                    values = ctypes.c_void_p(out_base + k * out_row)
                    status = c_get(component, out_vr, n_out_c, values) if v2 else c_get(component, out_vr, n_out_c,
                                                                                      values, n_out_c)
                    if status > 1:
                        raise FMUError(names[2], status, errors_since(mark)[-3:])

        def run(ts: Sequence[float], hs: Sequence[float], inputs: Any, outputs: Any) -> None:
            inputs = np.ascontiguousarray(inputs, dtype=np.float64)
            direct = outputs.dtype == np.float64 and outputs.flags.c_contiguous
            target = outputs if direct else np.empty(outputs.shape)
            assert inputs.shape == (len(hs), n_in) and target.shape == (len(hs), n_out)
            steps(ts, hs, inputs, target, len(messages))
            if not direct:
                outputs[...] = target

        return run

    def do_step(self, t: float, h: float) -> StepResult:
        """One communication step; FMUError with the last messages if refused."""
        mark = len(self.messages)
        try:
            if self.fmi_version == 2:
                self._fmu.fmi2DoStep(self._fmu.component, t, h, 1)
                return StepResult()
            ev, term, early, last = self._dostep_out
            self._fmu.fmi3DoStep(self._fmu.component, t, h, True, ctypes.byref(ev), ctypes.byref(term),
                                 ctypes.byref(early), ctypes.byref(last))
            return StepResult(bool(early.value), float(last.value))
        except FMICallException as exc:
            raise FMUError("fmi2DoStep" if self.fmi_version == 2 else "fmi3DoStep", exc.status,
                           self.errors_since(mark)[-3:]) from None

    def free(self) -> None:
        if getattr(self, "_fmu", None) is not None:
            try:
                self._fmu.freeInstance()
            finally:
                self._fmu = None
                self._cleanup()


def variables_of(model_description: Any) -> dict[str, Variable]:
    """The model description's variables by name, FMI 3 types named as FMI 2's."""
    out: dict[str, Variable] = {}
    for v in model_description.modelVariables:
        unit = v.unit or (v.declaredType.unit if v.declaredType is not None else "") or ""
        if v.type in _TYPE_NAMES:
            out[v.name] = Variable(v.name, v.valueReference, _TYPE_NAMES[v.type], v.causality, unit, v.start,
                                   v.description or "")
    return out
