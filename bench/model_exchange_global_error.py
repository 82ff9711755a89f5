"""Model Exchange's and Co-Simulation's global error per unit of tolerance,
side by side, over whole runs at 1 ms in stock fmpy, against Co-Simulation
at rtol 1e-11 read as Model Exchange reports (after each row's inputs are
set: right_limits): every case of tests/python/test_model_exchange_global_error.py
at rtol 1e-4 to 1e-10, sampled tables (or with repeated-time rows: `rows`).
The Co-Simulation runs at each rtol are read the same way.

    .venv/bin/python bench/model_exchange_global_error.py [FMU] [rows]

Prints, per case and rtol, error / (range x max(rtol, 1e-8)) of each output
for CS / ME (the issue's bar is 10) and the number of ME events.  About 80 s
on this machine; docs/model-exchange-accuracy.md gives the table.
"""

from __future__ import annotations

import sys
from pathlib import Path

from fmpy import simulate_fmu

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))
from test_model_exchange_global_error import ALL, RTOLS, errors_of_range, right_limits  # noqa: E402
from test_model_exchange_in_fmpy import last_per_time, step_events, table  # noqa: E402

OUTPUTS = ("q", "F_f", "F_ve", "E_B", "E_RE", "E_RL", "W_em")


def main() -> None:
    fmu = sys.argv[1] if len(sys.argv) > 1 and sys.argv[1] != "rows" else str(
        Path(__file__).resolve().parents[1] / "build" / "ConstantForceDEA.fmu")
    rows = "rows" in sys.argv[1:]
    for case, make in ALL.items():
        motion, volts, params = make()
        end = max(motion.end_time, max(volts.breakpoints(), default=0.0))
        kw = dict(start_time=0.0, stop_time=end, output_interval=1e-3, input=table(motion, volts, 0.0, end, rows),
                  start_values=params, logger=lambda *a: None, output=list(OUTPUTS))
        ref = right_limits(fmu, kw["input"], 1e-11, params, OUTPUTS)
        for rtol in RTOLS:
            cs = right_limits(fmu, kw["input"], rtol, params, OUTPUTS)
            raw = simulate_fmu(fmu, fmi_type="ModelExchange", relative_tolerance=rtol, **kw)
            me = last_per_time(raw)
            unit = max(rtol, 1e-8)
            e_cs, e_me = errors_of_range(ref, cs, OUTPUTS), errors_of_range(ref, me, OUTPUTS)
            cells = [f"{y} {e_cs[y] / unit:.2g}/{e_me[y] / unit:.2g}" for y in OUTPUTS]
            print(f"{case:22s} rtol {rtol:<6g} CS/ME: " + ", ".join(cells) + f"; ME events {step_events(raw)}", flush=True)


if __name__ == "__main__":
    main()
