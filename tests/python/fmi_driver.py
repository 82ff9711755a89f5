"""A thin FMI 2.0 driver over the FMU's C functions (through fmpy's bindings)
that returns statuses instead of raising, and records every log message, so
that tests can check what the FMU says about each call."""

from __future__ import annotations

import ctypes
from pathlib import Path
from typing import Any, Sequence

from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

OK, WARNING, DISCARD, ERROR, FATAL = range(5)


class RawFMU:
    def __init__(self, fmu_path: Path, name: str = "raw", logging_on: bool = False, instantiate: bool = True) -> None:
        self.md = read_model_description(str(fmu_path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}
        self.dir = extract(str(fmu_path))
        self.log: list[tuple[int, str, str]] = []
        self.cb = fmi2CallbackFunctions()
        self._logger = fmi2CallbackLoggerTYPE(self._on_log)
        self.cb.logger = self._logger
        self.cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir, modelIdentifier="ConstantForceDEA",
                               instanceName=name)
        # the raw C functions, without fmpy's status checks
        self.lib = self.slave.dll
        self.c: Any = None
        if instantiate:
            self.instantiate(logging_on)

    def _on_log(self, env: Any, inst: bytes, status: int, cat: bytes, msg: bytes) -> None:
        self.log.append((status, cat.decode(), msg.decode()))

    def instantiate(self, logging_on: bool = False, guid: str | None = None, kind: int = 1) -> Any:
        f = self.lib.fmi2Instantiate
        f.restype = ctypes.c_void_p
        f.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_void_p,
                      ctypes.c_int, ctypes.c_int]
        self.c = f(b"raw", kind, (guid or self.md.guid).encode(), b"file:///nowhere", ctypes.addressof(self.cb),
                   0, 1 if logging_on else 0)
        return self.c

    def call(self, name: str, *args: Any) -> int:
        f = getattr(self.lib, name)
        f.restype = ctypes.c_int
        return f(ctypes.c_void_p(self.c), *args)

    def messages(self, min_status: int = 0) -> list[str]:
        return [m for s, _, m in self.log if s >= min_status]

    # -- conveniences -----------------------------------------------------
    def setup(self, tol: float | None = 1e-9, start: float = 0.0, stop: float | None = None) -> int:
        return self.call("fmi2SetupExperiment", ctypes.c_int(tol is not None), ctypes.c_double(tol or 0.0),
                         ctypes.c_double(start), ctypes.c_int(stop is not None), ctypes.c_double(stop or 0.0))

    def set_real(self, values: dict[str, float]) -> int:
        n = len(values)
        vrs = (ctypes.c_uint * n)(*(self.vr[k] for k in values))
        vals = (ctypes.c_double * n)(*values.values())
        return self.call("fmi2SetReal", vrs, ctypes.c_size_t(n), vals)

    def set_bool(self, values: dict[str, bool]) -> int:
        n = len(values)
        vrs = (ctypes.c_uint * n)(*(self.vr[k] for k in values))
        vals = (ctypes.c_int * n)(*(int(v) for v in values.values()))
        return self.call("fmi2SetBoolean", vrs, ctypes.c_size_t(n), vals)

    def set_int(self, values: dict[str, int]) -> int:
        n = len(values)
        vrs = (ctypes.c_uint * n)(*(self.vr[k] for k in values))
        vals = (ctypes.c_int * n)(*values.values())
        return self.call("fmi2SetInteger", vrs, ctypes.c_size_t(n), vals)

    def get_real(self, names: Sequence[str]) -> list[float]:
        n = len(names)
        vrs = (ctypes.c_uint * n)(*(self.vr[k] for k in names))
        vals = (ctypes.c_double * n)()
        st = self.call("fmi2GetReal", vrs, ctypes.c_size_t(n), vals)
        assert st <= WARNING, f"fmi2GetReal returned {st}: {self.messages()}"
        return list(vals)

    def get(self, name: str) -> float:
        return self.get_real([name])[0]

    def init(self, params: dict[str, Any] | None = None, inputs: dict[str, float] | None = None,
             tol: float | None = 1e-9, start: float = 0.0) -> int:
        assert self.setup(tol, start) == OK
        for k, v in (params or {}).items():
            t = self.var[k].type
            st = self.set_bool({k: v}) if t == "Boolean" else self.set_int({k: v}) if t == "Integer" else self.set_real({k: v})
            if st != OK:
                return st
        assert self.call("fmi2EnterInitializationMode") == OK
        if inputs:
            assert self.set_real(inputs) <= WARNING
        return self.call("fmi2ExitInitializationMode")

    def step(self, t: float, h: float) -> int:
        return self.call("fmi2DoStep", ctypes.c_double(t), ctypes.c_double(h), ctypes.c_int(1))

    def real_status(self) -> tuple[int, float]:
        v = ctypes.c_double()
        st = self.call("fmi2GetRealStatus", ctypes.c_int(2), ctypes.byref(v))  # fmi2LastSuccessfulTime
        return st, v.value

    def bool_status(self) -> tuple[int, bool]:
        v = ctypes.c_int()
        st = self.call("fmi2GetBooleanStatus", ctypes.c_int(3), ctypes.byref(v))  # fmi2Terminated
        return st, bool(v.value)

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

    def free(self) -> None:
        if self.c:
            f = self.lib.fmi2FreeInstance
            f.restype = None
            f(ctypes.c_void_p(self.c))
            self.c = None
