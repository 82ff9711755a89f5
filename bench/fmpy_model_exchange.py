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
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))

from fmi_driver import fmu_for  # noqa: E402
from test_model_exchange_in_fmpy import CASES, MATRIX, table, windows  # noqa: E402

from deasim.runtime.resources import default_fmu_path  # noqa: E402
from deasim.tools.bench import fmpy_pairs  # noqa: E402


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
        cs, me, n_events = fmpy_pairs(fmu, tabs, dt, rtol, params, args.repeats)
        ratio = statistics.median(m / c for m, c in zip(me, cs))
        ratios.append(ratio)
        print(f"| {case} | {'rows' if events else 'sampled'} | {dt * 1e3:g} ms | {rtol:g} | "
              f"{statistics.median(me):.3f} | {statistics.median(cs):.3f} | {ratio:.2f} | {n_events} |", flush=True)
    print(f"ME / CS over the {len(ratios)} runs: min {min(ratios):.2f}, median {statistics.median(ratios):.2f}, "
          f"max {max(ratios):.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
