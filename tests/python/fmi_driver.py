"""RawFMU: the FMI 2.0 Co-Simulation driver most FMI tests use, the raw C
functions returning statuses instead of raising, every log message
recorded.  It is fmi_interfaces.Driver on "fmi2-cs" with this module's
historical names (guid, kind 1 by default)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from fmi_interfaces import DISCARD, ERROR, FATAL, OK, WARNING, Driver

__all__ = ["DISCARD", "ERROR", "FATAL", "OK", "WARNING", "RawFMU"]


class RawFMU(Driver):
    def __init__(self, fmu_path: Path, name: str = "raw", logging_on: bool = False, instantiate: bool = True) -> None:
        super().__init__(fmu_path, "fmi2-cs", name=name, logging_on=logging_on, instantiate=instantiate)

    def instantiate(self, logging_on: bool = False, guid: str | None = None, kind: int | None = 1) -> Any:
        return super().instantiate(logging_on, token=guid, kind=kind)

    def step(self, t: float, h: float, tol: float = 1e-9) -> int:
        return super().step(t, h, tol)
