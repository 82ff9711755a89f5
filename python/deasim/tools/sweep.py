"""Parameter sweeps and Monte Carlo studies on Dask.

A SPEC (JSON) names a scenario of the harness, the parameters to vary (a full
grid of listed values, or Monte Carlo draws) and the summary figures to keep
per run.  The points are drawn in the driver (so they do not depend on the
workers), each worker loads the FMU once and reuses its Actuator (fmi2Reset
between runs), and every run starts from the same reset state, so a result
does not depend on which worker computed it nor on how many there are.

SPEC:
{
  "scenario": "thrust",                       # a name of deasim.experiments.scenarios.SCENARIOS
  "scenario_args": {"v_max_mm_s": 0.8},       # fixed keyword arguments of the scenario
  "params": "FRAME.json" | {"elec.R_E": 1e5},  # base parameters (file relative to the SPEC)
  "vary": {
    "film.lambda_p": {"values": [2.5, 3.0]},        # grid
    "scenario.voltage": {"values": [3000, 4000]},   # a scenario argument
    "frame.K1": {"normal": {"rel": 0.05}},          # Monte Carlo: relative or absolute ("sd") spread
    "frame.K2": {"uniform": {"rel": 0.05}},         #   or {"low": ..., "high": ...}
  },
  "samples": 500, "seed": 1,                  # Monte Carlo only
  "summaries": ["on_thrust_mean_N", "on_thrust_band_N", "peak_i_B_A"]
}
A SPEC varies either by grid ("values") or by draws, not both.
"""

from __future__ import annotations

import csv
import itertools
import logging
import json
import math
import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np

from deasim.runtime.actuator import Actuator, FMUError, load_parameters
from deasim.runtime.resources import default_fmu_path
from deasim.experiments.scenarios import SCENARIOS, ScenarioOutput

DERIVED: dict[str, Callable[[ScenarioOutput], float]] = {
    "peak_i_B_A": lambda out: max(float(np.max(np.abs(r["i_B"]))) for r in out.runs.values()),
    "peak_E_field_V_m": lambda out: max(float(np.max(np.abs(r["E_field"]))) for r in out.runs.values()),
    "min_F_f_N": lambda out: min(float(np.min(r["F_f"])) for r in out.runs.values()),
}


@dataclass
class Spec:
    scenario: str
    scenario_args: dict[str, Any]
    params: dict[str, Any]
    vary: dict[str, dict[str, Any]]
    summaries: list[str]
    samples: int = 0
    seed: int = 0

    @classmethod
    def load(cls, path: str | Path) -> "Spec":
        path = Path(path)
        try:
            doc = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError) as exc:
            raise ValueError(f"cannot read the sweep SPEC {path}: {exc}") from exc
        return cls.from_dict(doc, base=path.parent)

    @classmethod
    def from_dict(cls, doc: dict[str, Any], base: Path | None = None) -> "Spec":
        scenario = doc.get("scenario")
        if scenario not in SCENARIOS:
            raise ValueError(f"SPEC scenario {scenario!r} is unknown; scenarios are {', '.join(SCENARIOS)}")
        params = doc.get("params") or {}
        if isinstance(params, str):
            p = Path(params)
            params = load_parameters(p if p.is_absolute() or base is None else base / p)
        vary = doc.get("vary") or {}
        if not vary:
            raise ValueError("SPEC 'vary' names no parameter")
        kinds = set()
        for name, how in vary.items():
            if not isinstance(how, dict) or len(how) != 1 or next(iter(how)) not in ("values", "normal", "uniform"):
                raise ValueError(f"SPEC vary[{name!r}] = {how!r}: expected {{'values': [...]}}, "
                                 "{'normal': {'rel'|'sd': ...}} or {'uniform': {'rel': ...} | {'low', 'high'}}")
            kinds.add("grid" if "values" in how else "draws")
        if len(kinds) > 1:
            raise ValueError("SPEC mixes a grid ('values') and Monte Carlo draws: use one kind per sweep")
        samples = int(doc.get("samples", 0))
        if "draws" in kinds and samples < 1:
            raise ValueError(f"SPEC samples = {samples}: Monte Carlo needs samples >= 1")
        summaries = list(doc.get("summaries") or [])
        if not summaries:
            raise ValueError("SPEC 'summaries' names no summary figure to keep")
        return cls(scenario, dict(doc.get("scenario_args") or {}), dict(params), vary, summaries, samples,
                   int(doc.get("seed", 0)))

    def base_value(self, name: str, act: Actuator | None = None) -> float:
        if name.startswith("scenario."):
            key = name.split(".", 1)[1]
            if key in self.scenario_args:
                return float(self.scenario_args[key])
            defaults = SCENARIOS[self.scenario].defaults()
            if key not in defaults:
                raise ValueError(f"SPEC varies scenario.{key}, which is no argument of the {self.scenario} scenario; "
                                 f"its arguments are {', '.join(defaults)}")
            return float(defaults[key])
        if name in self.params:
            return float(self.params[name])
        if act is not None:
            return float(act.parameter_value(name))
        from fmpy import read_model_description

        starts = {v.name: v.start for v in read_model_description(str(default_fmu_path())).modelVariables}
        if name not in starts:
            raise ValueError(f"SPEC varies {name!r}, which is no parameter of the FMU")
        return float(starts[name])

    def points(self, act: Actuator | None = None) -> list[dict[str, float]]:
        """Every run's varied values, in a fixed order."""
        names = list(self.vary)
        if all("values" in h for h in self.vary.values()):
            grids = [list(map(float, self.vary[n]["values"])) for n in names]
            return [dict(zip(names, combo)) for combo in itertools.product(*grids)]
        rng = np.random.default_rng(self.seed)
        base = {n: self.base_value(n, act) for n in names}
        pts: list[dict[str, float]] = [{} for _ in range(self.samples)]
        for n in names:
            (kind, how), = self.vary[n].items()
            if kind == "normal":
                z = rng.standard_normal(self.samples)
                vals = base[n] * (1 + how["rel"] * z) if "rel" in how else base[n] + how["sd"] * z
            else:
                if "rel" in how:
                    vals = base[n] * (1 + rng.uniform(-how["rel"], how["rel"], self.samples))
                else:
                    vals = rng.uniform(how["low"], how["high"], self.samples)
            for p, v in zip(pts, vals):
                p[n] = float(v)
        return pts


def summary_value(out: ScenarioOutput, key: str) -> float:
    if key in DERIVED:
        return DERIVED[key](out)
    node: Any = out.summary
    for part in split_key(key, out.summary):
        node = node[part]
    return float(node)


def split_key(key: str, tree: dict[str, Any]) -> list[str]:
    """A dotted path into the summary, where keys may hold dots themselves
    ("runs.0.8.delta_F_f_mean_N" -> runs / 0.8 / delta_F_f_mean_N)."""
    if key in tree:
        return [key]
    for k in tree:
        if key.startswith(k + ".") and isinstance(tree[k], dict):
            return [k] + split_key(key[len(k) + 1:], tree[k])
    raise KeyError(f"summary {key!r} not found; available: {', '.join(tree)} and {', '.join(DERIVED)}")


def run_point(act: Actuator, spec: Spec, index: int, point: dict[str, float]) -> dict[str, Any]:
    """One run: base parameters plus the point; a refused run is recorded."""
    row: dict[str, Any] = {"run": index, **point}
    params = dict(spec.params)
    kwargs = dict(spec.scenario_args)
    for name, value in point.items():
        if name.startswith("scenario."):
            kwargs[name.split(".", 1)[1]] = value
        else:
            params[name] = value
    try:
        with act.overridden(params):
            out = SCENARIOS[spec.scenario](act, **kwargs)
        for key in spec.summaries:
            row[key] = summary_value(out, key)
        row["error"] = ""
    except (FMUError, ValueError, KeyError, RuntimeError) as exc:
        for key in spec.summaries:
            row[key] = math.nan
        row["error"] = str(exc).replace("\n", " ")
    return row


def run_serial(spec: Spec, fmu: str | Path | None = None, progress: bool = False) -> list[dict[str, Any]]:
    """Every point one by one in this process, with one Actuator."""
    with Actuator(fmu) as act:
        pts = spec.points(act)
        it: Iterable = enumerate(pts)
        if progress:
            from tqdm import tqdm

            it = tqdm(it, total=len(pts), unit="run", disable=None)
        return [run_point(act, spec, i, p) for i, p in it]


# -- Dask ----------------------------------------------------------------------------

SWEEP_EXTRA_MISSING = ("deasim sweep runs on Dask, which is the `sweep` extra: "
                       "pip install 'deasim[sweep]' (dask[distributed] and pyarrow)")


def require_dask() -> None:
    """A clear message, naming the extra, when Dask is not installed."""
    import importlib.util

    if importlib.util.find_spec("distributed") is None:
        raise ModuleNotFoundError(SWEEP_EXTRA_MISSING)


try:
    from distributed.diagnostics.plugin import WorkerPlugin
except ImportError:  # without the sweep extra: run_serial still works, run_dask says what to install
    WorkerPlugin = object  # type: ignore[misc, assignment]


class ActuatorPlugin(WorkerPlugin):  # type: ignore[misc]
    """Gives each worker one Actuator, loaded once from the FMU's bytes (so a
    remote worker needs deasim installed but not the FMU file)."""

    name = "deasim-actuator"

    def __init__(self, fmu_bytes: bytes) -> None:
        self.fmu_bytes = fmu_bytes

    def setup(self, worker: Any) -> None:
        folder = Path(tempfile.mkdtemp(prefix="deasim-worker-"))
        path = folder / "ConstantForceDEA.fmu"
        path.write_bytes(self.fmu_bytes)
        worker.deasim_actuator = Actuator(path)

    def teardown(self, worker: Any) -> None:
        act = getattr(worker, "deasim_actuator", None)
        if act is not None:
            act.close()


def _task(spec_doc: dict[str, Any], index: int, point: dict[str, float]) -> dict[str, Any]:
    from distributed import get_worker

    act = get_worker().deasim_actuator
    row = run_point(act, Spec(**spec_doc), index, point)
    row["worker_pid"] = os.getpid()
    return row


def run_dask(spec: Spec, scheduler: str | None = None, workers: int | None = None, fmu: str | Path | None = None,
             progress: bool = False) -> list[dict[str, Any]]:
    """The points as Dask tasks: on a local cluster of `workers` processes
    (default: one per core), or on the dask.distributed scheduler at the
    given address."""
    require_dask()
    from distributed import Client, LocalCluster, as_completed

    fmu_path = Path(fmu) if fmu else default_fmu_path()
    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        n = workers or os.cpu_count() or 1
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                               silence_logs=logging.ERROR)
        client = Client(cluster)
    try:
        client.register_plugin(ActuatorPlugin(fmu_path.read_bytes()))
        with Actuator(fmu_path) as act:
            pts = spec.points(act)
        doc = spec.__dict__
        futures = [client.submit(_task, doc, i, p, pure=False) for i, p in enumerate(pts)]
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=len(futures), unit="run", disable=None)
        rows = []
        for fut in as_completed(futures):
            rows.append(fut.result())
            if bar is not None:
                bar.update(1)
        if bar is not None:
            bar.close()
        return sorted(rows, key=lambda r: r["run"])
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


# -- results --------------------------------------------------------------------------


def write_results(spec: Spec, rows: list[dict[str, Any]], out: str | Path) -> list[Path]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cols = ["run"] + list(spec.vary) + spec.summaries + ["error"]
    paths = [out / "results.csv"]
    with open(paths[0], "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in rows:
            w.writerow([repr(r[c]) if isinstance(r[c], float) else r[c] for c in cols])
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        print("results.parquet skipped: pyarrow is not installed (pip install 'deasim[sweep]')")
    else:
        table = pa.table({c: [r[c] for r in rows] for c in cols})
        pq.write_table(table, out / "results.parquet")
        paths.append(out / "results.parquet")
    paths += figures(spec, rows, out)
    (out / "spec.json").write_text(json.dumps(spec.__dict__, indent=2) + "\n")
    return paths


def figures(spec: Spec, rows: list[dict[str, Any]], out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in rows if not r["error"]]
    paths = []
    for name in spec.vary:
        fig, axs = plt.subplots(len(spec.summaries), 1, figsize=(7, 2.6 * len(spec.summaries)), squeeze=False)
        x = np.array([r[name] for r in ok])
        for ax, key in zip(axs[:, 0], spec.summaries):
            y = np.array([r[key] for r in ok])
            if "values" in spec.vary[name]:
                ax.plot(x, y, "o", alpha=0.7)
            else:
                ax.plot(x, y, ".", alpha=0.5)
            ax.set(xlabel=name, ylabel=key)
            ax.grid(alpha=0.3)
        axs[0, 0].set_title(f"{spec.scenario}: summaries against {name} ({len(ok)} runs, {len(rows) - len(ok)} failed)")
        fig.tight_layout()
        p = out / f"sweep_{name.replace('.', '_')}.png"
        fig.savefig(p, dpi=110)
        plt.close(fig)
        paths.append(p)
    return paths


def describe(spec: Spec, rows: list[dict[str, Any]]) -> str:
    ok = [r for r in rows if not r["error"]]
    lines = [f"{len(rows)} runs, {len(ok)} succeeded, {len(rows) - len(ok)} refused by the FMU"]
    for key in spec.summaries:
        v = np.array([r[key] for r in ok])
        if v.size:
            lines.append(f"  {key}: mean {np.mean(v):.6g}, std {np.std(v):.3g}, min {np.min(v):.6g}, "
                         f"max {np.max(v):.6g}, 5-95 % [{np.percentile(v, 5):.6g}, {np.percentile(v, 95):.6g}]")
    for r in [r for r in rows if r["error"]][:5]:
        lines.append(f"  run {r['run']} refused: {r['error']}")
    return "\n".join(lines)


def sweep(spec_path: str | Path, out: str | Path, scheduler: str | None = None, workers: int | None = None,
          fmu: str | Path | None = None, progress: bool = False,
          params: dict[str, Any] | None = None) -> tuple[list[dict[str, Any]], float]:
    """Runs a SPEC; `params` (deasim sweep --params, a film from deasim
    identify for instance) override the SPEC's base parameters."""
    spec = Spec.load(spec_path)
    spec.params.update(params or {})
    t0 = time.perf_counter()
    rows = run_dask(spec, scheduler, workers, fmu, progress)
    wall = time.perf_counter() - t0
    write_results(spec, rows, out)
    return rows, wall
