"""The shipped examples run: the Monte Carlo sweep of examples/ (shortened
to a handful of samples, fed the designed frame it names), and the designed
frame itself, which must still be the default film's flat-thrust design."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_the_sweep_example_runs_every_sample_on_the_designed_frame(tmp_path):
    spec = json.loads((EXAMPLES / "sweep-hinge-spread.json").read_text())
    spec["samples"] = 4  # 500 in the example
    spec["params"] = str(EXAMPLES / spec["params"])
    short = tmp_path / "sweep.json"
    short.write_text(json.dumps(spec))
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "deasim", "sweep", str(short), "--workers", "1", "--out", str(out),
                        "--quiet"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    rows = list(csv.DictReader(next(out.glob("*.csv")).open()))
    assert len(rows) == 4
    for row in rows:
        for name in spec["summaries"]:
            assert row.get(name) not in (None, ""), (name, row)
    # a few percent of spread in the joints keeps the designed frame's band small
    assert all(float(row["on_thrust_band_percent_of_F_ref"]) < 50 for row in rows), rows


def test_the_designed_frame_example_is_the_default_films_flat_thrust_design():
    from deasim import Actuator
    from deasim.experiments.scenarios import thrust

    values = json.loads((EXAMPLES / "frame-designed.json").read_text())["values"]
    with Actuator(**values) as act:
        summary = thrust(act).summary
    assert summary["on_thrust_band_percent_of_F_ref"] < 5.0, summary


def test_the_slider_offset_study_runs_and_checks_itself_against_eq_38():
    """The Python-only study of an offset slider line: its first check is that
    the offset basis at e = 0 equals the seed's eq. (38)."""
    import re

    # shortened: 4 generations of the global search instead of 60 (the checks are the same)
    r = subprocess.run([sys.executable, str(EXAMPLES / "slider_offset_study.py")], capture_output=True, text=True,
                       timeout=600, env={**os.environ, "DEASIM_EXAMPLE_MAXITER": "4"})
    assert r.returncode == 0, r.stdout + r.stderr
    check = float(re.search(r"e=0 check (\S+)", r.stdout).group(1))
    assert check < 1e-8, r.stdout
    assert "offset band" in r.stdout and "band check" in r.stdout, r.stdout


def test_the_vhb_example_draws_the_readmes_figure_and_its_numbers(tmp_path):
    """examples/vhb4910_actuator.py identifies the film from the committed
    VHB 4910 tests and runs the work cycle with both films; the README quotes
    its F_f at the stroke's end (262 N against the defaults' 10 N)."""
    import re

    png = tmp_path / "figure.png"
    r = subprocess.run([sys.executable, str(EXAMPLES / "vhb4910_actuator.py"), "--out", str(png)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert png.stat().st_size > 10_000
    peaks = [float(v) for v in re.findall(r"F_f up to ([-0-9.e+]+) N", r.stdout)]
    assert len(peaks) == 2, r.stdout
    assert round(peaks[0]) == 10 and round(peaks[1], -1) == 260, peaks


def test_the_real_time_example_is_the_position_control_scenario_bit_for_bit(tmp_path):
    """examples/realtime/position_control_1khz.c runs the scenario's PI
    controller from C, one step per period (here without waiting for the
    1 kHz clock): every row equals deasim's own run of the scenario, and it
    reports each step's cost against the 1 ms deadline."""
    import numpy as np

    from deasim.experiments.load_scenarios import position_control
    from deasim.runtime.load import LoadActuator

    csv_file = tmp_path / "rt.csv"
    r = subprocess.run([sys.executable, str(EXAMPLES / "realtime" / "run_position_control_1khz.py"), "--no-wait",
                        "--csv", str(csv_file)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "6000 periods of 1 ms" in r.stdout and "p99.99" in r.stdout and "misses" in r.stdout, r.stdout
    c_rows = np.genfromtxt(csv_file, delimiter=",", names=True)
    with LoadActuator() as act:
        ours = position_control(act).runs["control"]
    for name in ("time", "x_set", "x", "V_B", "F_ext", "error", "F_a"):
        assert np.array_equal(c_rows[name], ours[name]), name
