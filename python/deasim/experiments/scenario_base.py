"""What every scenario is: a named run with its outputs, summary and figures."""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from deasim.runtime.actuator import Result

MM = 1e-3


@dataclass
class ScenarioOutput:
    name: str
    runs: dict[str, Result]
    summary: dict[str, Any]
    notes: list[str] = field(default_factory=list)

    def write_csv(self, path: str | Path) -> Path:
        """All runs in one CSV with a `run` column."""
        path = Path(path)
        first = next(iter(self.runs.values()))
        names = list(first.names)
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["run"] + names)
            for label, res in self.runs.items():
                for i in range(len(res)):
                    w.writerow([label] + [repr(float(res.data[n][i])) for n in names])
        return path


@dataclass(frozen=True)
class Scenario:
    """A named experiment: its run, which returns the runs and the summary,
    and its figures (a function name in figure_module, imported when the
    figures are drawn, so that running needs no plotting library loaded).
    `driver` says which FMU it runs on: "position" (Actuator, the platform
    moved from outside) or "load" (LoadActuator, the platform free)."""

    name: str
    title: str
    run: Callable[..., ScenarioOutput]
    figure_function: str
    driver: str = "position"
    figure_module: str = "deasim.experiments.figures"

    def __call__(self, act: Any, **kwargs: Any) -> ScenarioOutput:
        return self.run(act, **kwargs)

    def defaults(self) -> dict[str, Any]:
        import inspect

        return {k: p.default for k, p in inspect.signature(self.run).parameters.items()
                if p.default is not inspect.Parameter.empty}

    def figures(self, out: ScenarioOutput, folder: Path) -> list[Path]:
        import importlib

        folder.mkdir(parents=True, exist_ok=True)
        return getattr(importlib.import_module(self.figure_module), self.figure_function)(out, folder)


