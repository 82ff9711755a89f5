"""Sweeps and Monte Carlo on Dask: identical to a serial run and
independent of the number of workers; failed runs are recorded."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from deasim.tools.sweep import Spec, run_dask, run_serial, write_results
from deasim.runtime.resources import default_parameters

DEFAULTS = default_parameters()

SPEC = {
    "scenario": "thrust",
    "scenario_args": {"v_max_mm_s": 2.0},
    "vary": {"scenario.voltage": {"values": [3000.0, 4000.0]}, "elec.R_E": {"values": [1e5, -1.0, 3e5]}},
    "summaries": ["on_thrust_mean_N", "on_thrust_band_N", "peak_E_field_V_m"],
}


@pytest.fixture(scope="module")
def spec() -> Spec:
    return Spec.from_dict(SPEC)


@pytest.fixture(scope="module")
def serial(spec, fmu_path):
    return run_serial(spec, fmu_path)


def strip(rows):
    return [{k: v for k, v in r.items() if k != "worker_pid"} for r in rows]


def same(a, b) -> bool:
    if a.keys() != b.keys():
        return False
    return all(a[k] == b[k] or (isinstance(a[k], float) and math.isnan(a[k]) and math.isnan(b[k])) for k in a)


def test_grid_points_and_recorded_failures(spec, serial):
    assert len(serial) == 6
    assert [(r["scenario.voltage"], r["elec.R_E"]) for r in serial][:3] == [(3000.0, 1e5), (3000.0, -1.0), (3000.0, 3e5)]
    bad = [r for r in serial if r["elec.R_E"] < 0]
    assert len(bad) == 2 and all("elec.R_E = -1 is out of range" in r["error"] for r in bad)
    assert all(math.isnan(r["on_thrust_band_N"]) for r in bad)
    good = [r for r in serial if not r["error"]]
    assert all(np.isfinite(r["on_thrust_mean_N"]) for r in good)
    # the field grows with the voltage
    assert good[2]["peak_E_field_V_m"] > good[0]["peak_E_field_V_m"]


@pytest.mark.parametrize("workers", [1, 2])
def test_dask_results_equal_the_serial_run_for_any_worker_count(spec, serial, workers, fmu_path):
    rows = run_dask(spec, workers=workers, fmu=fmu_path)
    assert len(rows) == len(serial)
    assert all(same(a, b) for a, b in zip(strip(rows), serial))
    if workers == 2:
        assert len({r["worker_pid"] for r in rows}) == 2  # both workers took part


def test_monte_carlo_draws_are_seeded_and_relative(fmu_path):
    doc = {"scenario": "thrust", "vary": {"frame.K1": {"normal": {"rel": 0.05}}, "frame.K3": {"uniform": {"rel": 0.1}}},
           "samples": 200, "seed": 7, "summaries": ["on_thrust_band_N"]}
    a, b = Spec.from_dict(doc).points(), Spec.from_dict(doc).points()
    assert a == b
    k1 = np.array([p["frame.K1"] for p in a]) / DEFAULTS["frame.K1"] - 1
    k3 = np.array([p["frame.K3"] for p in a]) / DEFAULTS["frame.K3"] - 1
    assert abs(np.std(k1) - 0.05) < 0.01 and np.max(np.abs(k3)) <= 0.1
    assert Spec.from_dict({**doc, "seed": 8}).points() != a


def test_bad_specs_are_refused_readably():
    with pytest.raises(ValueError, match="scenario 'nope' is unknown"):
        Spec.from_dict({**SPEC, "scenario": "nope"})
    with pytest.raises(ValueError, match="mixes a grid"):
        Spec.from_dict({**SPEC, "vary": {"g": {"values": [0]}, "frame.K1": {"normal": {"rel": 0.1}}}, "samples": 3})
    with pytest.raises(ValueError, match="samples >= 1"):
        Spec.from_dict({**SPEC, "vary": {"frame.K1": {"normal": {"rel": 0.1}}}})
    with pytest.raises(ValueError, match="expected"):
        Spec.from_dict({**SPEC, "vary": {"frame.K1": {"lognormal": 1}}})


def test_results_files_and_cli(spec, serial, tmp_path, fmu_path):
    paths = write_results(spec, serial, tmp_path / "res")
    names = {p.name for p in paths}
    assert {"results.csv", "results.parquet", "sweep_scenario_voltage.png", "sweep_elec_R_E.png"} <= names
    import pyarrow.parquet as pq

    table = pq.read_table(tmp_path / "res" / "results.parquet").to_pydict()
    assert table["on_thrust_mean_N"][0] == serial[0]["on_thrust_mean_N"]
    spec_file = tmp_path / "spec.json"
    spec_file.write_text(json.dumps(SPEC))
    r = subprocess.run([sys.executable, "-m", "deasim", "--fmu", str(fmu_path), "sweep", str(spec_file), "--workers", "2",
                        "--out", str(tmp_path / "cli"), "--quiet"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "6 runs, 4 succeeded, 2 refused by the FMU" in r.stdout and "wall time" in r.stdout
    rows = list(csvrows(tmp_path / "cli" / "results.csv"))
    assert float(rows[0]["on_thrust_mean_N"]) == serial[0]["on_thrust_mean_N"]


def csvrows(path: Path):
    import csv

    with open(path, newline="") as fh:
        yield from csv.DictReader(fh)


def test_showcase_spec_is_valid():
    spec = Spec.load(Path(__file__).resolve().parents[2] / "examples" / "sweep-hinge-spread.json")
    assert spec.samples == 500 and set(spec.vary) == {"frame.K1", "frame.K2", "frame.K3"}
    assert spec.params["frame.enabled"] is True and "frame.K3" in spec.params


def test_an_existing_scheduler_is_used_by_address(spec, serial, fmu_path):
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster:
        rows = run_dask(spec, scheduler=cluster.scheduler_address, fmu=fmu_path)
    assert all(same(a, b) for a, b in zip(strip(rows), serial))
