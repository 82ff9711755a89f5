"""One raw driver for the four interfaces of an FMU: FMI 2.0 and 3.0,
Co-Simulation and Model Exchange.  It calls the binary's C functions through
ctypes (no status checks of its own), returns statuses and records every log
message, so that the same test can check what each interface says about each
call.  In Model Exchange, `step(t, h)` integrates the FMU's own derivatives
over [t, t + h] (scipy's BDF, with the FMU's analytic Jacobian from its
directional derivatives) the way an importing tool's solver would, and
reports fmi2Discard when the FMU refuses an evaluation."""

from __future__ import annotations

import ctypes
import multiprocessing.util
import re
import shutil
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np
import pytest
from fmpy import extract, read_model_description

from deasim.runtime.fmu import start_up

OK, WARNING, DISCARD, ERROR, FATAL = range(5)
INTERFACES = ("fmi2-cs", "fmi2-me", "fmi3-cs", "fmi3-me")

c_double_p = ctypes.POINTER(ctypes.c_double)
c_uint_p = ctypes.POINTER(ctypes.c_uint)

LOGGER2 = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)
LOGGER3 = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)
ALLOC = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_size_t, ctypes.c_size_t)
FREE = ctypes.CFUNCTYPE(None, ctypes.c_void_p)


class Callbacks2(ctypes.Structure):
    _fields_ = [("logger", LOGGER2), ("allocateMemory", ALLOC), ("freeMemory", FREE),
                ("stepFinished", ctypes.c_void_p), ("componentEnvironment", ctypes.c_void_p)]


class EventInfo2(ctypes.Structure):
    _fields_ = [("newDiscreteStatesNeeded", ctypes.c_int), ("terminateSimulation", ctypes.c_int),
                ("nominalsOfContinuousStatesChanged", ctypes.c_int), ("valuesOfContinuousStatesChanged", ctypes.c_int),
                ("nextEventTimeDefined", ctypes.c_int), ("nextEventTime", ctypes.c_double)]


_libc = ctypes.CDLL(None)
_libc.calloc.restype = ctypes.c_void_p
_libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
_libc.free.argtypes = [ctypes.c_void_p]


# Messages of the FMU whose reason is empty ("...: " with nothing after the
# colon), collected from every driver; conftest fails the test that logged one.
WITHOUT_REASON: list[str] = []
_EMPTY_REASON = re.compile(r":\s*($|[;,)\]])")


def empty_reason(message: str) -> bool:
    """A colon followed by nothing (or by closing punctuation): a reason left out."""
    return bool(_EMPTY_REASON.search(message))


# Each FMU file is unzipped once per process (a pytest-xdist worker or the
# session) and the folder removed when the process ends; the binary loaded
# from it serves every Driver (its instances share nothing: no global state).
# multiprocessing's finalizers, not atexit: a child started with fork ends
# without running atexit but runs these, and starts with the parent's
# cleared (so it removes only what it unzipped itself).
_EXTRACTED: dict[tuple[str, float], str] = {}


def extracted(path: Path) -> str:
    key = (str(Path(path).resolve()), Path(path).stat().st_mtime)
    if key not in _EXTRACTED:
        folder = extract(str(path))
        multiprocessing.util.Finalize(None, shutil.rmtree, args=(folder, True), exitpriority=0)
        _EXTRACTED[key] = folder
    return _EXTRACTED[key]


_DESCRIPTIONS: dict[tuple[str, float], Any] = {}


def model_description(path: Path) -> Any:
    """fmpy's reading of an FMU's model description, once per file and process."""
    key = (str(Path(path).resolve()), Path(path).stat().st_mtime)
    if key not in _DESCRIPTIONS:
        _DESCRIPTIONS[key] = read_model_description(str(path))
    return _DESCRIPTIONS[key]


def fmu_for(interface: str, fmi2_path: Path) -> Path:
    """The FMU file of an interface: NAME.fmu for FMI 2, NAME-fmi3.fmu beside it for FMI 3."""
    return fmi2_path if interface.startswith("fmi2") else fmi2_path.with_name(fmi2_path.stem + "-fmi3.fmu")


class Driver:
    def __init__(self, fmu_path: Path, interface: str = "fmi2-cs", name: str = "raw", logging_on: bool = False,
                 instantiate: bool = True, early_return: bool = False) -> None:
        assert interface in INTERFACES, interface
        self.interface = interface
        self.v3 = interface.startswith("fmi3")
        self.me = interface.endswith("me")
        self.path = fmu_for(interface, Path(fmu_path))
        self.md = model_description(self.path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}
        self.token = self.md.guid
        self.identifier = (self.md.modelExchange if self.me else self.md.coSimulation).modelIdentifier
        self.dir = extracted(self.path)
        platform = "x86_64-linux" if self.v3 else "linux64"
        self.lib = ctypes.CDLL(str(Path(self.dir) / "binaries" / platform / f"{self.identifier}.so"))
        self.log: list[tuple[int, str, str]] = []
        self.name = name
        self.early_return = early_return
        self.c: Any = None
        self._setup: tuple[bool, float, float, bool, float] = (False, 0.0, 0.0, False, 0.0)
        self.time = 0.0
        self.last_successful = 0.0
        self.terminated = False
        self.early = False
        self.states = [v for v in self.md.modelVariables if any(
            d.derivative is not None and d.derivative.name == v.name for d in self.md.modelVariables)]
        self.derivatives = [v for v in self.md.modelVariables if v.derivative is not None]
        self.nx = len(self.derivatives)
        if self.v3:
            self._log3 = LOGGER3(self._on_log3)
        else:
            self._log2 = LOGGER2(self._on_log2)
            self._alloc = ALLOC(lambda n, s: _libc.calloc(n, s))
            self._free = FREE(lambda p: _libc.free(p))
            self.cb = Callbacks2(self._log2, self._alloc, self._free, None, None)
        if instantiate:
            self.instantiate(logging_on)

    # -- logging ---------------------------------------------------------------------
    def _on_log2(self, env: Any, inst: bytes, status: int, cat: bytes, msg: bytes) -> None:
        self._record(status, cat.decode(), msg.decode())

    def _on_log3(self, env: Any, status: int, cat: bytes, msg: bytes) -> None:
        self._record(status, cat.decode(), msg.decode())

    def _record(self, status: int, category: str, message: str) -> None:
        self.log.append((status, category, message))
        if empty_reason(message):
            WITHOUT_REASON.append(message)

    def messages(self, min_status: int = 0) -> list[str]:
        return [m for s, _, m in self.log if s >= min_status]

    # -- raw calls ---------------------------------------------------------------------
    def fn(self, name: str) -> Any:
        f = getattr(self.lib, name)
        f.restype = ctypes.c_int
        return f

    def call(self, name: str, *args: Any) -> int:
        """A function of the instance's standard by its FMI 2 name (mapped to FMI 3)."""
        return self.fn(self.fname(name))(ctypes.c_void_p(self.c), *args)

    def fname(self, fmi2_name: str) -> str:
        if not self.v3:
            return fmi2_name
        table = {"fmi2GetReal": "fmi3GetFloat64", "fmi2SetReal": "fmi3SetFloat64", "fmi2GetInteger": "fmi3GetInt32",
                 "fmi2SetInteger": "fmi3SetInt32", "fmi2GetFMUstate": "fmi3GetFMUState",
                 "fmi2SetFMUstate": "fmi3SetFMUState", "fmi2FreeFMUstate": "fmi3FreeFMUState",
                 "fmi2SerializedFMUstateSize": "fmi3SerializedFMUStateSize",
                 "fmi2SerializeFMUstate": "fmi3SerializeFMUState", "fmi2DeSerializeFMUstate": "fmi3DeserializeFMUState",
                 "fmi2GetDerivatives": "fmi3GetContinuousStateDerivatives", "fmi2NewDiscreteStates": "fmi3UpdateDiscreteStates"}
        return table.get(fmi2_name, "fmi3" + fmi2_name[4:])

    def instantiate(self, logging_on: bool = False, token: str | None = None, kind: int | None = None) -> Any:
        tok = (token or self.token).encode()
        if self.v3:
            if self.me and kind is None:
                f = self.lib.fmi3InstantiateModelExchange
                f.restype = ctypes.c_void_p
                f.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_bool, ctypes.c_bool,
                              ctypes.c_void_p, LOGGER3]
                self.c = f(self.name.encode(), tok, b"", False, logging_on, None, self._log3)
            else:
                f = self.lib.fmi3InstantiateCoSimulation
                f.restype = ctypes.c_void_p
                f.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_bool, ctypes.c_bool,
                              ctypes.c_bool, ctypes.c_bool, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p,
                              LOGGER3, ctypes.c_void_p]
                self.c = f(self.name.encode(), tok, b"", False, logging_on, False, self.early_return, None, 0, None,
                           self._log3, None)
        else:
            f = self.lib.fmi2Instantiate
            f.restype = ctypes.c_void_p
            f.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_void_p,
                          ctypes.c_int, ctypes.c_int]
            self.c = f(self.name.encode(), (0 if self.me else 1) if kind is None else kind, tok, b"file:///nowhere",
                       ctypes.addressof(self.cb), 0, 1 if logging_on else 0)
        return self.c

    def free(self) -> None:
        if self.c:
            f = self.lib.fmi3FreeInstance if self.v3 else self.lib.fmi2FreeInstance
            f.restype = None
            f(ctypes.c_void_p(self.c))
            self.c = None

    # -- life cycle ----------------------------------------------------------------------
    def setup(self, tol: float | None = 1e-9, start: float = 0.0, stop: float | None = None) -> int:
        """fmi2SetupExperiment, or FMI 3's arguments of fmi3EnterInitializationMode;
        the driver's clock moves to the start only when the FMU takes it (a
        refused call changes nothing, on either side)."""
        if self.v3:  # FMI 3 passes them to fmi3EnterInitializationMode
            self._setup = (tol is not None, tol or 0.0, start, stop is not None, stop or 0.0)
            return OK
        st = self.call("fmi2SetupExperiment", ctypes.c_int(tol is not None), ctypes.c_double(tol or 0.0),
                       ctypes.c_double(start), ctypes.c_int(stop is not None), ctypes.c_double(stop or 0.0))
        if st in (OK, WARNING):
            self.time = self.last_successful = start
        return st

    def enter_init(self) -> int:
        if self.v3:
            td, tol, start, sd, stop = self._setup
            st = self.call("fmi2EnterInitializationMode", ctypes.c_bool(td), ctypes.c_double(tol),
                           ctypes.c_double(start), ctypes.c_bool(sd), ctypes.c_double(stop))
            if st in (OK, WARNING):
                self.time = self.last_successful = start
            return st
        return self.call("fmi2EnterInitializationMode")

    def completed_integrator_step(self) -> tuple[int, bool]:
        """fmi2/3CompletedIntegratorStep: its status and enterEventMode."""
        ev, term = (ctypes.c_bool(), ctypes.c_bool()) if self.v3 else (ctypes.c_int(), ctypes.c_int())
        st = self.call("fmi2CompletedIntegratorStep", (ctypes.c_bool if self.v3 else ctypes.c_int)(1),
                       ctypes.byref(ev), ctypes.byref(term))
        return st, bool(ev.value)

    def exit_init(self) -> int:
        st = self.call("fmi2ExitInitializationMode")
        if self.me and st in (OK, WARNING):
            st = max(st, self.event_update())
            st = max(st, self.call("fmi2EnterContinuousTimeMode"))
        return st

    def event_update(self) -> int:
        """The event iteration of Model Exchange: whether the states changed is in self.states_changed."""
        if self.v3:
            flags = [ctypes.c_bool() for _ in range(5)]
            nxt = ctypes.c_double()
            st = self.call("fmi2NewDiscreteStates", *(ctypes.byref(f) for f in flags), ctypes.byref(nxt))
            self.states_changed = bool(flags[3].value)
        else:
            info = EventInfo2()
            st = self.call("fmi2NewDiscreteStates", ctypes.byref(info))
            self.states_changed = bool(info.valuesOfContinuousStatesChanged)
        return st

    def init(self, params: dict[str, Any] | None = None, inputs: dict[str, float] | None = None,
             tol: float | None = 1e-9, start: float = 0.0) -> int:
        """deasim's one FMI 2/3 start-up (deasim.runtime.fmu.start_up) on the
        raw calls: the status of a parameter refused, or of leaving
        initialisation (setting up and entering it must succeed)."""

        class Refused(Exception):
            pass

        def enter(*_: Any) -> int:
            if self.v3:  # FMI 3 gives the experiment to fmi3EnterInitializationMode
                self.setup(tol, start)
            return self.enter_init()

        raw = {"setupExperiment": lambda *_: self.setup(tol, start), "enterInitializationMode": enter,
               "exitInitializationMode": lambda *_: self.exit_init()}
        last = [OK]

        def call(name: str, *args: Any) -> None:
            last[0] = raw[name](*args)
            if name != "exitInitializationMode":
                assert last[0] == OK, (name, self.messages()[-3:])

        def set_parameters() -> None:
            for k, v in (params or {}).items():
                st = self.set_any({k: v})
                if st != OK:
                    raise Refused(st)

        def set_inputs() -> None:
            if inputs:
                assert self.set_real(inputs) <= WARNING

        try:
            start_up(call, 3 if self.v3 else 2, tol, start, set_parameters, set_inputs)
        except Refused as refused:
            return int(refused.args[0])
        return last[0]

    def terminate(self) -> int:
        return self.call("fmi2Terminate")

    def reset(self) -> int:
        self.time = self.last_successful = 0.0
        return self.call("fmi2Reset")

    # -- values --------------------------------------------------------------------------
    def _refs(self, names: Sequence[str]) -> Any:
        return (ctypes.c_uint * len(names))(*(self.vr[k] for k in names))

    def set_real(self, values: dict[str, float]) -> int:
        n = len(values)
        vrs, vals = self._refs(list(values)), (ctypes.c_double * n)(*values.values())
        extra = (ctypes.c_size_t(n),) if self.v3 else ()
        return self.call("fmi2SetReal", vrs, ctypes.c_size_t(n), vals, *extra)

    def set_int(self, values: dict[str, int]) -> int:
        n = len(values)
        vrs, vals = self._refs(list(values)), (ctypes.c_int * n)(*values.values())
        extra = (ctypes.c_size_t(n),) if self.v3 else ()
        return self.call("fmi2SetInteger", vrs, ctypes.c_size_t(n), vals, *extra)

    def set_bool(self, values: dict[str, Any]) -> int:
        n = len(values)
        vrs = self._refs(list(values))
        if self.v3:
            vals = (ctypes.c_bool * n)(*(bool(v) for v in values.values()))
            return self.call("fmi3SetBoolean", vrs, ctypes.c_size_t(n), vals, ctypes.c_size_t(n))
        vals = (ctypes.c_int * n)(*(int(v) for v in values.values()))
        return self.call("fmi2SetBoolean", vrs, ctypes.c_size_t(n), vals)

    def set_any(self, values: dict[str, Any]) -> int:
        worst = OK
        for k, v in values.items():
            t = self.var[k].type
            st = (self.set_bool({k: v}) if t == "Boolean" else self.set_int({k: v}) if t in ("Integer", "Int32")
                  else self.set_real({k: v}))
            worst = max(worst, st)
        return worst

    def get_reals(self, names: Sequence[str]) -> tuple[int, list[float]]:
        n = len(names)
        vrs, vals = self._refs(names), (ctypes.c_double * n)()
        extra = (ctypes.c_size_t(n),) if self.v3 else ()
        st = self.call("fmi2GetReal", vrs, ctypes.c_size_t(n), vals, *extra)
        return st, list(vals)

    def get_real(self, names: Sequence[str]) -> list[float]:
        st, vals = self.get_reals(names)
        assert st <= WARNING, f"GetReal returned {st}: {self.messages()[-3:]}"
        return vals

    def get(self, name: str) -> float:
        return self.get_real([name])[0]

    def get_int(self, name: str) -> int:
        v = ctypes.c_int()
        vrs = self._refs([name])
        extra = (ctypes.c_size_t(1),) if self.v3 else ()
        assert self.call("fmi2GetInteger", vrs, ctypes.c_size_t(1), ctypes.byref(v), *extra) <= WARNING
        return v.value

    def outputs(self) -> list[str]:
        return [v.name for v in self.md.modelVariables if v.causality == "output" and v.type in ("Real", "Float64")]

    # -- stepping ------------------------------------------------------------------------
    def step(self, t: float, h: float, tol: float = 1e-9) -> int:
        """fmi2DoStep / fmi3DoStep, or in Model Exchange the integration of the
        FMU's derivatives from t to t + h."""
        if self.me:
            return self._integrate(t, h, tol)
        if self.v3:
            ev, term, early, last = ctypes.c_bool(), ctypes.c_bool(), ctypes.c_bool(), ctypes.c_double()
            st = self.call("fmi3DoStep", ctypes.c_double(t), ctypes.c_double(h), ctypes.c_bool(True), ctypes.byref(ev),
                           ctypes.byref(term), ctypes.byref(early), ctypes.byref(last))
            if st in (OK, WARNING, DISCARD):
                self.last_successful, self.terminated, self.early = last.value, term.value, early.value
            return st
        return self.call("fmi2DoStep", ctypes.c_double(t), ctypes.c_double(h), ctypes.c_int(1))

    def _array(self, getter: str, n: int) -> tuple[int, np.ndarray]:
        buf = (ctypes.c_double * max(n, 1))()
        st = self.call(getter, buf, ctypes.c_size_t(n))
        return st, np.array(buf[:n])

    def continuous_states(self) -> tuple[int, np.ndarray]:
        return self._array("fmi2GetContinuousStates", self.nx)

    def nominals(self) -> tuple[int, np.ndarray]:
        return self._array("fmi2GetNominalsOfContinuousStates", self.nx)

    def set_time(self, t: float) -> int:
        return self.call("fmi2SetTime", ctypes.c_double(t))

    def set_states(self, x: np.ndarray) -> int:
        buf = (ctypes.c_double * self.nx)(*x)
        return self.call("fmi2SetContinuousStates", buf, ctypes.c_size_t(self.nx))

    def derivatives_at(self, t: float, x: np.ndarray) -> tuple[int, np.ndarray]:
        self.set_time(t)
        self.set_states(x)
        return self._array("fmi2GetDerivatives", self.nx)

    def _integrate(self, t: float, h: float, tol: float) -> int:
        """scipy's BDF on the FMU's derivatives, its Jacobian by directional
        derivatives; a refused evaluation is a refused step (the FMU stays at t)."""
        from scipy.integrate import solve_ivp

        if abs(t - self.time) > 1e-9 * max(1.0, abs(self.time)):
            self.log.append((ERROR, "driver", f"step from {t} but the integration is at {self.time}"))
            return ERROR
        st, x0 = self.continuous_states()
        if st > WARNING:
            return st
        _, nominal = self.nominals()
        refused: list[int] = []

        def f(tt: float, x: np.ndarray) -> np.ndarray:
            s, dx = self.derivatives_at(tt, x)
            if s > WARNING:
                refused.append(s)
                raise FloatingPointError
            return dx

        def jac(tt: float, x: np.ndarray) -> np.ndarray:
            self.set_time(tt)
            self.set_states(x)
            return self.jacobian()

        try:
            sol = solve_ivp(f, (t, t + h), x0, method="BDF", rtol=tol, atol=tol * nominal, jac=jac, first_step=None)
            ok = sol.success
        except FloatingPointError:
            ok = False
        if not ok:
            self.set_time(t)
            self.set_states(x0)
            return refused[0] if refused else DISCARD
        self.set_time(t + h)
        self.set_states(sol.y[:, -1])
        ev, term = (ctypes.c_bool(), ctypes.c_bool()) if self.v3 else (ctypes.c_int(), ctypes.c_int())
        st = self.call("fmi2CompletedIntegratorStep", (ctypes.c_bool if self.v3 else ctypes.c_int)(1),
                       ctypes.byref(ev), ctypes.byref(term))
        self.time = self.last_successful = t + h
        if ev.value:  # a step event, handled as a tool does
            st = max(st, self.call("fmi2EnterEventMode"), self.event_update(), self.call("fmi2EnterContinuousTimeMode"))
        return st

    def real_status(self) -> tuple[int, float]:
        """fmi2LastSuccessfulTime (FMI 2 CS), the last fmi3DoStep's lastSuccessfulTime, or the integration's time."""
        if self.v3 or self.me:
            return OK, self.last_successful
        v = ctypes.c_double()
        st = self.call("fmi2GetRealStatus", ctypes.c_int(2), ctypes.byref(v))
        return st, v.value

    def bool_status(self) -> tuple[int, bool]:
        """fmi2Terminated (FMI 2 CS), or the last fmi3DoStep's terminateSimulation."""
        if self.v3 or self.me:
            return OK, self.terminated
        v = ctypes.c_int()
        st = self.call("fmi2GetBooleanStatus", ctypes.c_int(3), ctypes.byref(v))
        return st, bool(v.value)

    def jacobian(self) -> np.ndarray:
        """d der(x) / d x of Model Exchange, column by column from the directional derivatives."""
        J = np.empty((self.nx, self.nx))
        ders = [d.name for d in self.derivatives]
        states = [s.name for s in self.states_in_derivative_order()]
        for j, s in enumerate(states):
            J[:, j] = self.dd(ders, [s], [1.0])
        return J

    def states_in_derivative_order(self) -> list[Any]:
        return [d.derivative for d in self.derivatives]

    def dd(self, unknowns: Sequence[str], knowns: Sequence[str], seed: Sequence[float]) -> np.ndarray:
        nu, nk = len(unknowns), len(knowns)
        u, k = self._refs(unknowns), self._refs(knowns)
        s, out = (ctypes.c_double * nk)(*seed), (ctypes.c_double * nu)()
        if self.v3:
            st = self.call("fmi3GetDirectionalDerivative", u, ctypes.c_size_t(nu), k, ctypes.c_size_t(nk), s,
                           ctypes.c_size_t(nk), out, ctypes.c_size_t(nu))
        else:
            st = self.call("fmi2GetDirectionalDerivative", u, ctypes.c_size_t(nu), k, ctypes.c_size_t(nk), s, out)
        assert st == OK, (st, self.messages()[-2:])
        return np.array(out[:])

    # -- FMU states ----------------------------------------------------------------------
    def recover(self, saved: ctypes.c_void_p) -> int:
        """What a master does after a step returned fmi2Discard to go on: FMI 2
        Co-Simulation is in stepFailed, where only restoring a state taken
        before the step leads back (FMI 2.0.4, 4.2.4: fmi2DoStep and fmi2SetXXX
        are not allowed there, fmi2SetFMUstate is); FMI 3 stays in Step Mode
        ("the computation may continue", FMI 3.0, 4.2.1)."""
        if self.v3 or self.me:
            return OK
        return self.set_state(saved)

    def get_state(self) -> ctypes.c_void_p:
        s = ctypes.c_void_p()
        assert self.call("fmi2GetFMUstate", ctypes.byref(s)) == OK
        return s

    def set_state(self, s: ctypes.c_void_p) -> int:
        return self.call("fmi2SetFMUstate", s)

    def free_state(self, s: ctypes.c_void_p) -> int:
        return self.call("fmi2FreeFMUstate", ctypes.byref(s))

    def serialize(self, s: ctypes.c_void_p) -> bytes:
        size = ctypes.c_size_t()
        assert self.call("fmi2SerializedFMUstateSize", s, ctypes.byref(size)) == OK
        buf = (ctypes.c_char * size.value)()
        assert self.call("fmi2SerializeFMUstate", s, buf, size) == OK
        return bytes(buf)

    def deserialize(self, blob: bytes) -> tuple[int, ctypes.c_void_p]:
        s = ctypes.c_void_p()
        buf = (ctypes.c_char * max(len(blob), 1)).from_buffer_copy(blob or b"\0")
        st = self.call("fmi2DeSerializeFMUstate", buf, ctypes.c_size_t(len(blob)), ctypes.byref(s))
        return st, s


def binary_of(fmu_path: Path, interface: str, into: Path) -> Path:
    """The binary of an interface's FMU, extracted into a folder."""
    path = fmu_for(interface, fmu_path)
    with zipfile.ZipFile(path) as z:
        z.extractall(into)
    platform = "x86_64-linux" if interface.startswith("fmi3") else "linux64"
    return next((into / "binaries" / platform).glob("*.so"))


def declared_dependencies(drv: Driver) -> dict[str, set[str]]:
    """ModelStructure: FMI 2 (indices) or FMI 3 (value references) to names."""
    with zipfile.ZipFile(drv.path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    out: dict[str, set[str]] = {}
    if drv.v3:
        by_vr = {v.valueReference: v.name for v in drv.md.modelVariables}
        for tag in ("Output", "ContinuousStateDerivative"):
            for u in root.find("ModelStructure").findall(tag):
                kinds = u.get("dependenciesKind", "").split()
                deps = [by_vr[int(i)] for i in u.get("dependencies", "").split()]
                assert len(kinds) == len(deps) and set(kinds) <= {"dependent"}
                out[by_vr[int(u.get("valueReference"))]] = set(deps)
    else:
        names = [v.get("name") for v in root.find("ModelVariables").findall("ScalarVariable")]
        for tag in ("Outputs", "Derivatives"):
            for u in root.find("ModelStructure").find(tag):
                out[names[int(u.get("index")) - 1]] = {names[int(i) - 1] for i in u.get("dependencies", "").split()}
    return out


def value_of(drv: Driver, name: str) -> float:
    if name.startswith("der("):
        k = [d.name for d in drv.derivatives].index(name)
        _, dx = drv._array("fmi2GetDerivatives", drv.nx)
        return float(dx[k])
    return drv.get(name)


def central_difference(drv: Driver, unknown: str, known: str, input_step: float | None = None) -> float:
    """d unknown / d known by a central difference of what the FMU gives when
    the known is set: an input, by input_step, or (Model Exchange) a
    continuous state, by a millionth of its magnitude or nominal; the charge
    by a thousandth of itself (every quantity is linear or quadratic in it,
    so the difference is exact for a step far above rounding)."""
    states = [d.derivative.name for d in drv.derivatives]
    vals = []
    if known not in states:
        assert input_step is not None, f"{known} is an input: give its step"
        base = drv.get(known)
        for sgn in (1, -1):
            drv.set_real({known: base + sgn * input_step})
            vals.append(value_of(drv, unknown))
        drv.set_real({known: base})
        return (vals[0] - vals[1]) / (2 * input_step)
    i = states.index(known)
    _, x = drv.continuous_states()
    _, nominal = drv.nominals()
    h = 1e-3 * abs(drv.get("q")) if known == "state.q" else 1e-6 * max(abs(x[i]), nominal[i])
    for sgn in (1, -1):
        xx = x.copy()
        xx[i] += sgn * h
        drv.set_states(xx)
        vals.append(value_of(drv, unknown))
    drv.set_states(x)
    return (vals[0] - vals[1]) / (2 * h)


def check_directional_derivatives(drv: Driver, input_step: Callable[[str], float], every_declared_live: bool) -> int:
    """Every declared pair (unknown, known) of ModelStructure against a
    central difference (to 1e-6), and every undeclared one zero both ways:
    the inputs, and in Model Exchange the continuous states, as knowns; the
    real outputs and (ME) the derivatives as unknowns.  every_declared_live:
    a declared dependency must not vanish at the point.  The pairs checked."""
    deps = declared_dependencies(drv)
    inputs = [v.name for v in drv.md.modelVariables if v.causality == "input"]
    states = [d.derivative.name for d in drv.derivatives]
    knowns = inputs + (states if drv.me else [])
    real = {v.name for v in drv.md.modelVariables if v.type in ("Real", "Float64")}
    unknowns = [u for u in deps if u in real and (drv.me or not u.startswith("der("))]
    checked = 0
    for u in unknowns:
        for k in knowns:
            analytic = float(drv.dd([u], [k], [1.0])[0])
            fd = central_difference(drv, u, k, None if k in states else input_step(k))
            scale = max(abs(fd), abs(analytic))
            if k not in deps[u]:
                size = abs(value_of(drv, u)) if not u.startswith("der(") else 1.0
                assert analytic == 0.0 and abs(fd) <= 1e-9 * max(1.0, size), \
                    f"{u} depends on {k} ({fd:.3g}) but ModelStructure does not say so"
                continue
            assert scale > 0.0 or not every_declared_live, f"{u} is declared to depend on {k}, but does not"
            assert analytic == pytest.approx(fd, rel=1e-6, abs=1e-9 * scale), f"d {u} / d {k}: {analytic} vs {fd}"
            checked += 1
    return checked


# FMI 2.0 Co-Simulation, the interface most FMI tests use, with its historical
# names (guid, kind 1 by default)
class RawFMU(Driver):
    def __init__(self, fmu_path: Path, name: str = "raw", logging_on: bool = False, instantiate: bool = True) -> None:
        super().__init__(fmu_path, "fmi2-cs", name=name, logging_on=logging_on, instantiate=instantiate)

    def instantiate(self, logging_on: bool = False, guid: str | None = None, kind: int | None = 1) -> Any:
        return super().instantiate(logging_on, token=guid, kind=kind)

    def step(self, t: float, h: float, tol: float = 1e-9) -> int:
        return super().step(t, h, tol)
