"""Stock fmpy's Model Exchange run against its Co-Simulation run of the same
FMU fed the same table, over the matrix of
tests/python/test_model_exchange_in_fmpy.py (the same cases, tables, windows,
intervals and tolerances): the medians over repeated rounds (CS then ME in each)
of their wall times, the median of their ratio round by round, and the ME
run's events.  Printed, never
asserted (the test checks completion and agreement; a timed test on a shared
machine would give a different verdict from run to run).

    .venv/bin/python bench/fmpy_model_exchange.py [--repeats N] [--fmi 2|3]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))

from fmi_driver import fmu_for  # noqa: E402
from test_model_exchange_in_fmpy import CASES, MATRIX, step_events, table, windows  # noqa: E402

from deasim.runtime.resources import default_fmu_path  # noqa: E402


def timed_runs(fmu: Path, tabs: list[tuple[float, float, np.ndarray]], dt: float, rtol: float, params: dict,
               repeats: int) -> tuple[list[float], list[float], int]:
    """CS's and ME's wall times over the windows, for each of `repeats`
    rounds (CS then ME on each window: a pair sees the same machine) after
    one round not counted, and ME's events."""
    md = read_model_description(str(fmu))
    cs, me = [0.0] * repeats, [0.0] * repeats
    events = 0
    for r in range(-1, repeats):  # round -1 warms up
        for t0, t1, tab in tabs:
            kw = dict(start_time=t0, stop_time=t1, output_interval=dt, input=tab, relative_tolerance=rtol,
                      start_values=params, output=["F_f"], model_description=md, logger=lambda *a: None)
            start = time.perf_counter()
            simulate_fmu(str(fmu), fmi_type="CoSimulation", **kw)
            t_cs = time.perf_counter() - start
            start = time.perf_counter()
            res = simulate_fmu(str(fmu), fmi_type="ModelExchange", **kw)
            t_me = time.perf_counter() - start
            if r < 0:
                events += step_events(res)
            else:
                cs[r] += t_cs
                me[r] += t_me
    return cs, me, events


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--fmi", type=int, choices=(2, 3), default=2)
    args = parser.parse_args()
    fmu = fmu_for(f"fmi{args.fmi}-me", default_fmu_path())
    print(f"{fmu.name}: medians of {args.repeats} rounds, CS then ME in each; ME / CS the median of the rounds' ratios")
    print("| case | table | interval | rtol | ME s | CS s | ME / CS | ME events |")
    print("|---|---|---|---|---|---|---|---|")
    ratios = []
    for case, events, dt, rtol in MATRIX:
        motion, volts, params = CASES[case]()
        tabs = [(t0, t1, table(motion, volts, t0, t1, events)) for t0, t1 in windows(motion, volts, dt)]
        cs, me, n_events = timed_runs(fmu, tabs, dt, rtol, params, args.repeats)
        ratio = statistics.median(m / c for m, c in zip(me, cs))
        ratios.append(ratio)
        print(f"| {case} | {'rows' if events else 'sampled'} | {dt * 1e3:g} ms | {rtol:g} | "
              f"{statistics.median(me):.3f} | {statistics.median(cs):.3f} | {ratio:.2f} | {n_events} |", flush=True)
    print(f"ME / CS over the {len(ratios)} runs: min {min(ratios):.2f}, median {statistics.median(ratios):.2f}, "
          f"max {max(ratios):.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
