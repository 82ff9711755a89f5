"""Committed reference results of the named scenarios, and the FMI
cross-check folder.

`python -m deasim reference` reruns every scenario at the defaults and
compares each output of each run with the committed reference deasim/data/reference/NAME.csv, within
REL_TOL of that signal's range; `--update` rewrites the files on purpose
(never the tests)."""

from __future__ import annotations

import csv
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

import numpy as np

from deasim.runtime.actuator import Actuator
from deasim.runtime.resources import default_fmu_path, reference_dir
from deasim.experiments.scenarios import SCENARIOS, ScenarioOutput, work_cycle_profiles

REFERENCE_DIR = reference_dir()
ROWS_PER_RUN = 200
REL_TOL = 1e-6  # of each signal's range within its run: well above the solver noise
TOLERANCE = 1e-10  # solver tolerance of the reference runs: close to the exact solution


def reference_rows(n: int) -> np.ndarray:
    """Evenly spread row indices, first and last included."""
    return np.unique(np.round(np.linspace(0, n - 1, min(n, ROWS_PER_RUN))).astype(int))


def run_reference(name: str, act: Actuator) -> ScenarioOutput:
    return SCENARIOS[name](act)


def write_reference(out: ScenarioOutput, path: Path) -> Path:
    names = list(next(iter(out.runs.values())).names)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["run"] + names)
        for label, res in out.runs.items():
            for i in reference_rows(len(res)):
                w.writerow([label] + [f"{float(res.data[n][i]):.14g}" for n in names])
    return path


def read_reference(path: Path) -> dict[str, dict[str, np.ndarray]]:
    runs: dict[str, dict[str, list[float]]] = {}
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader)
        for row in reader:
            cols = runs.setdefault(row[0], {n: [] for n in header[1:]})
            for n, v in zip(header[1:], row[1:]):
                cols[n].append(float(v))
    return {label: {n: np.asarray(v) for n, v in cols.items()} for label, cols in runs.items()}


@dataclass
class Mismatch:
    run: str
    column: str
    error: float
    scale: float
    time: float
    expected: float
    actual: float

    def __str__(self) -> str:
        return (f"run {self.run!r}, {self.column}: off by {self.error:.3g} ({self.error / self.scale:.3g} of its range "
                f"{self.scale:.3g}) at t = {self.time:.6g} s: reference {self.expected:.10g}, now {self.actual:.10g}")


def compare(out: ScenarioOutput, reference: dict[str, dict[str, np.ndarray]], rel_tol: float = REL_TOL) -> list[str]:
    """Every output of every run against the reference; returns the problems."""
    problems: list[str] = []
    if set(out.runs) != set(reference):
        problems.append(f"runs differ: now {sorted(out.runs)}, reference {sorted(reference)}")
    for label, res in out.runs.items():
        ref = reference.get(label)
        if ref is None:
            continue
        rows = reference_rows(len(res))
        if len(rows) != len(ref["time"]) or np.max(np.abs(res["time"][rows] - ref["time"])) > 1e-9:
            problems.append(f"run {label!r}: the time grid changed (the scenario's profile or step is different)")
            continue
        missing = set(ref) - set(res.names)
        if missing:
            problems.append(f"run {label!r}: outputs gone: {sorted(missing)}")
        for name in ref:
            if name not in res.names:
                continue
            expected, actual = ref[name], res[name][rows]
            # near-constant signals: compare with their size (1e-5 of it), not their range
            scale = max(float(np.ptp(expected)), 1e-5 * float(np.max(np.abs(expected))), 1e-300)
            err = np.abs(actual - expected)
            k = int(np.argmax(err))
            if not err[k] <= rel_tol * scale:
                problems.append(str(Mismatch(label, name, float(err[k]), scale, float(ref["time"][k]),
                                             float(expected[k]), float(actual[k]))))
    return problems


def check_all(names: Iterable[str] | None = None, update: bool = False, act: Actuator | None = None) -> dict[str, list[str]]:
    """Reruns the scenarios; compares with (or, with update, rewrites) the references."""
    own = act is None
    act = act or Actuator(tolerance=TOLERANCE)
    report: dict[str, list[str]] = {}
    try:
        for name in names or SCENARIOS:
            out = run_reference(name, act)
            path = REFERENCE_DIR / f"{name}.csv"
            if update:
                write_reference(out, path)
                report[name] = []
            elif not path.exists():
                report[name] = [f"{path} is missing: run `python -m deasim reference --update` to create it"]
            else:
                report[name] = compare(out, read_reference(path))
    finally:
        if own:
            act.close()
    return report


# -- FMI cross-check folder ------------------------------------------------------


def write_crosscheck(folder: str | Path, dt: float = 0.01, tolerance: float = TOLERANCE) -> Path:
    """A folder in the layout of the FMI cross-check rules: the FMU, the inputs
    (_in.csv, with repeated times at discontinuities), the outputs this tool
    computes (_ref.csv), the experiment (_ref.opt) and a README."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    fmu = default_fmu_path()
    shutil.copy(fmu, folder / "ConstantForceDEA.fmu")
    # half a second of rest first, so that the voltage step is not at the
    # start time (where masters differ in which side of a jump they apply)
    motion, volts, t_open = work_cycle_profiles(t_rest=0.5)
    with Actuator(fmu, tolerance=tolerance) as act:
        table = act.input_table(motion, volts, dt=dt)
        res = act.run(motion, volts, dt=dt)
        outputs = act.outputs
    with open(folder / "ConstantForceDEA_in.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(table.dtype.names)
        for row in table:
            w.writerow([repr(float(v)) for v in row])
    with open(folder / "ConstantForceDEA_ref.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(("time",) + outputs)
        for i in range(len(res)):
            w.writerow([repr(float(res["time"][i]))] + [repr(float(res[n][i])) for n in outputs])
    (folder / "ConstantForceDEA_ref.opt").write_text(
        f"StartTime, {float(res['time'][0])!r}\nStopTime, {float(res['time'][-1])!r}\nStepSize, {dt!r}\nRelTol, {tolerance!r}\n")
    (folder / "README.md").write_text(
        "# ConstantForceDEA cross-check\n\n"
        "The seed's work cycle at the default parameters: 0.5 s at rest at 14 mm and 0 V, then 4 kV stepped on\n"
        "and opening 14 -> 36 mm with a\n"
        f"trapezoidal velocity (0.8 mm/s peak, 0.5 s ramps), 0 V from t = {t_open:g} s and closing back.\n\n"
        "- `ConstantForceDEA.fmu`: FMI 2.0 co-simulation, linux64.\n"
        "- `ConstantForceDEA_in.csv`: inputs V_B (V), x (m), v (m/s), a (m/s2). A time that appears twice is a\n"
        "  discontinuity: the first row holds before it (used at initialisation), the second after it. Inputs\n"
        "  are set at each communication point and held over the step; the FMU itself moves x along\n"
        "  x + v*tau + a*tau^2/2 within the step.\n"
        "- `ConstantForceDEA_ref.csv`: every Real output at every communication point, as deasim computes it.\n"
        "- `ConstantForceDEA_ref.opt`: start, stop, communication step and relative tolerance.\n\n"
        "Communication points are the multiples of StepSize plus every time that appears twice in _in.csv.\n"
        "Replay with fmpy: `simulate_fmu('ConstantForceDEA.fmu', stop_time=..., output_interval=StepSize,\n"
        "relative_tolerance=RelTol, input=fmpy.util.read_csv('ConstantForceDEA_in.csv'))`.\n")
    return folder
