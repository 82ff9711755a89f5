"""Benchmarks of the FMU on the default work cycle: numbers printed, never
asserted.  `python -m deasim bench`."""

from __future__ import annotations

import argparse
import platform
import statistics
import subprocess
import time
from pathlib import Path
from typing import Callable, TypeVar

import numpy as np

from deasim.runtime.actuator import Actuator
from deasim.runtime.fmu import STEP_LOOP_ENV
from deasim.runtime.resources import data_dir, default_fmu_path, default_parameters
from deasim.experiments.scenarios import work_cycle_profiles


def machine() -> str:
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import os

    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, {platform.system()} {platform.release()}"


def c_driver(repeats: int) -> str:
    """Runs the C driver (built by CMake, shipped beside the FMUs as
    deasim/data/bench_dostep) on the binary of the packaged FMU."""
    import shutil

    from fmpy import extract, read_model_description

    exe = data_dir() / "bench_dostep"
    if not exe.exists():
        return f"(C driver not found at {exe}: ./build.sh builds it into the package data)"
    fmu = default_fmu_path()
    unzipped = extract(str(fmu))
    try:
        so = Path(unzipped) / "binaries" / "linux64" / "ConstantForceDEA.so"
        guid = read_model_description(str(fmu)).guid
        out = subprocess.run([str(exe), str(so), guid, str(repeats)], capture_output=True, text=True, timeout=600)
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    return out.stdout + out.stderr


def _callgrind_count(command: list[str], function: str) -> int | None:
    """Instructions callgrind counts inside `function` over the command."""
    import os
    import re
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        out_file = os.path.join(tmp, "cg.out")
        run = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out_file}",
                              f"--toggle-collect={function}", *command], capture_output=True, text=True, timeout=1800)
    total = re.search(r"Collected : (\d+)", run.stderr)
    return int(total.group(1)) if total else None


def run_cycle_driver() -> Path | None:
    """bench/run_cycle.c as ./build.sh builds it (build/run_cycle in a checkout)."""
    exe = Path(__file__).resolve().parents[3] / "build" / "run_cycle"
    return exe if exe.exists() else None


def callgrind_per_step(steps: tuple[float, ...] = (1e-3, 1e-2, 0.1)) -> tuple[str, dict[float, float]]:
    """Instructions per fmi2DoStep from callgrind (deterministic, unlike
    times on a shared machine): the C driver on the packaged FMU's binary,
    the default 6 kV cycle at tolerance 1e-6, counting inside fmi2DoStep;
    then the load FMU (ConstantForceDEA_Load) over 1 s at its default inputs
    (released at rest, it runs into its stop) in 1 ms steps."""
    import re
    import shutil

    from fmpy import extract, read_model_description

    from deasim.runtime.resources import LOAD_MODEL, fmu_path

    exe = data_dir() / "bench_dostep"
    if shutil.which("valgrind") is None or not exe.exists():
        return "(callgrind: valgrind or the C driver is missing; ./build.sh bench installs valgrind)", {}
    lines, per_step = [], {}
    fmu = default_fmu_path()
    unzipped = extract(str(fmu))
    try:
        so = Path(unzipped) / "binaries" / "linux64" / "ConstantForceDEA.so"
        guid = read_model_description(str(fmu)).guid
        for h in steps:
            total = _callgrind_count([str(exe), str(so), guid, "1", "1e-6", "5", repr(h)], "fmi2DoStep")
            out = subprocess.run([str(exe), str(so), guid, "1", "1e-6", "5", repr(h)], capture_output=True,
                                 text=True, timeout=600).stdout
            n = re.search(r"^\s*\S+\s+(\d+)\s", out, re.M)
            if not (total and n):
                lines.append(f"  {h:g} s steps: callgrind gave no count")
                continue
            per_step[h] = total / int(n.group(1))
            lines.append(f"  ConstantForceDEA, {h:g} s steps: {per_step[h]:,.0f} instructions per fmi2DoStep "
                         f"({int(n.group(1))} steps)")
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    driver = run_cycle_driver()
    load = fmu_path(None, LOAD_MODEL, 2)
    if driver is None:
        lines.append("  ConstantForceDEA_Load: build/run_cycle is missing (./build.sh builds it)")
        return "\n".join(lines), per_step
    unzipped = extract(str(load))
    try:
        so = Path(unzipped) / "binaries" / "linux64" / "ConstantForceDEA_Load.so"
        guid = read_model_description(str(load)).guid
        total = _callgrind_count([str(driver), "2", str(so), guid, "any", "1.0", "101"], "fmi2DoStep")
        if total:
            lines.append(f"  ConstantForceDEA_Load, 1 ms steps over 1 s from rest into its stop: "
                         f"{total / 1000:,.0f} instructions per fmi2DoStep (1000 steps)")
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    return "\n".join(lines), per_step


def _per_step_counts(command: list[str], n: int) -> np.ndarray | None:
    """Instructions inside fmi2DoStep of each of the first n doSteps of a
    driver that dumps callgrind's count after each (its client request):
    deterministic, and the worst step is seen, not only the mean."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        out_file = Path(tmp) / "steps.out"
        run = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out_file}",
                              "--toggle-collect=fmi2DoStep", "--combine-dumps=yes", "--dump-instr=no",
                              "--dump-line=no", *command], capture_output=True, text=True, timeout=1800)
        if run.returncode != 0 or not out_file.exists():
            return None
        with open(out_file) as fh:
            counts = [int(line.split()[1]) for line in fh if line.startswith("summary:")]
    return np.asarray(counts[:n], dtype=float) if len(counts) >= n else None


T = TypeVar("T")


def _position_binary(run: Callable[[str, str], T]) -> T:
    """run(binary, token) on the packaged position FMU's Linux binary."""
    import shutil

    from fmpy import extract, read_model_description

    fmu = default_fmu_path()
    unzipped = extract(str(fmu))
    try:
        return run(str(Path(unzipped) / "binaries" / "linux64" / "ConstantForceDEA.so"),
                   read_model_description(str(fmu)).guid)
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)


def step_costs(h: float) -> np.ndarray | None:
    """Instructions of every fmi2DoStep of the default 6 kV work cycle at
    step h (the C driver's per-step dumps). None without valgrind or the
    driver."""
    import shutil

    exe = data_dir() / "bench_dostep"
    if shutil.which("valgrind") is None or not exe.exists():
        return None
    n = int(round(56.0 / h))  # the driver's cycle: 2 x 28 s; the last dump is the program's end
    return _position_binary(lambda so, guid: _per_step_counts([str(exe), so, guid, "1", "1e-6", "5", repr(h)], n))


def step_cost_report(steps: tuple[float, ...] = (1e-3, 1e-2)) -> list[str]:
    """The worst doStep (and where), the 99.99th percentile and the mean of
    the default work cycle (voltage on at 0 s, off at 28 s), and the steps
    around both switches."""
    lines = []
    for h in steps:
        a = step_costs(h)
        if a is None:
            lines.append(f"  {h:g} s steps: no per-step counts (valgrind or build/bench_dostep with its client "
                         "requests missing)")
            continue
        t = np.arange(a.size) * h
        worst = int(np.argmax(a))
        active = t < 26.5  # the voltage on and the platform moving (the cycle's opening)
        lines.append(f"  {h:g} s steps ({a.size}): worst {a[worst]:,.0f} instructions at t = {t[worst]:.3f} s, "
                     f"p99.99 {np.percentile(a, 99.99):,.0f}, mean {a.mean():,.0f} (active part 0-26.5 s: "
                     f"{a[active].mean():,.0f})")
        off = int(round(28.0 / h))
        lines.append("    voltage on at 0 s, the first steps: " + ", ".join(f"{v:,.0f}" for v in a[:5]))
        lines.append("    voltage off at 28 s, the first steps: " + ", ".join(f"{v:,.0f}" for v in a[off:off + 5]))
    return lines


def jump_costs(volts: float, h: float) -> np.ndarray | None:
    """Instructions of every doStep of a voltage jump at rest (14 mm): 0 V,
    `volts` from 0.1 s, 0 V from 1.1 s to 2.1 s, in steps of h."""
    import shutil

    exe = data_dir() / "bench_dostep"
    if shutil.which("valgrind") is None or not exe.exists():
        return None
    n = int(round(2.1 / h))
    return _position_binary(lambda so, guid: _per_step_counts([str(exe), so, guid, "jump", repr(volts), repr(h)], n))


def jump_report(steps: tuple[float, ...] = (1e-3, 1e-2), volts: tuple[float, ...] = (1000.0, 3000.0, 6000.0)) -> list[str]:
    """The steps around a voltage jump from 0 to 1, 3 and 6 kV and back."""
    lines = []
    for h in steps:
        for V in volts:
            a = jump_costs(V, h)
            if a is None:
                lines.append(f"  {h:g} s steps, 0 -> {V / 1e3:g} kV: no per-step counts")
                continue
            on, off = int(round(0.1 / h)), int(round(1.1 / h))
            lines.append(f"  {h:g} s steps, 0 -> {V / 1e3:g} kV -> 0: worst {a.max():,.0f}; on: "
                         + ", ".join(f"{v:,.0f}" for v in a[on:on + 4]) + "; off: "
                         + ", ".join(f"{v:,.0f}" for v in a[off:off + 4]) + f"; at rest {np.median(a):,.0f}")
    return lines


def load_step_report(seconds: float = 1.0) -> list[str]:
    """Every 1 ms doStep of the load FMU released at rest into its stop
    (its impacts): the worst, where, p99.99, the mean and the five dearest."""
    import shutil

    from fmpy import extract, read_model_description

    from deasim.runtime.resources import LOAD_MODEL, fmu_path

    exe = Path(__file__).resolve().parents[3] / "build" / "run_cycle_steps"
    if shutil.which("valgrind") is None or not exe.exists():
        return ["  the load FMU: no per-step counts (valgrind or build/run_cycle_steps missing)"]
    load = fmu_path(None, LOAD_MODEL, 2)
    unzipped = extract(str(load))
    try:
        so = Path(unzipped) / "binaries" / "linux64" / "ConstantForceDEA_Load.so"
        n = int(round(seconds / 1e-3))
        a = _per_step_counts([str(exe), "2", str(so), read_model_description(str(load)).guid, "any", repr(seconds),
                              "101"], n)
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    if a is None:
        return ["  the load FMU: callgrind gave no per-step counts"]
    dearest = np.argsort(a)[::-1][:5]
    return [f"  ConstantForceDEA_Load, 1 ms steps over {seconds:g} s from rest into its stop: worst {a.max():,.0f} at "
            f"t = {1e-3 * int(np.argmax(a)):.3f} s, p99.99 {np.percentile(a, 99.99):,.0f}, mean {a.mean():,.0f}; "
            "the dearest: " + ", ".join(f"{a[k]:,.0f} at {1e-3 * k:.3f} s" for k in sorted(dearest))]


def wall_report(steps: tuple[float, ...] = (1e-3, 1e-2), runs: int = 5) -> list[str]:
    """Each doStep's wall time on the default work cycle, the minimum of
    `runs` runs per step (the C driver's wall mode)."""
    exe = data_dir() / "bench_dostep"
    if not exe.exists():
        return ["  (the C driver is missing)"]

    def run(so: str, guid: str) -> list[str]:
        return [subprocess.run([str(exe), so, guid, "wall", repr(h), str(runs)], capture_output=True, text=True,
                               timeout=1800).stdout.strip() for h in steps]

    return [f"  {line}" for line in _position_binary(run)]


def c_ns_per_step(text: str) -> dict[float, float]:
    """The C driver's median ns per doStep, by communication step, from its table."""
    import re

    found = {}
    for m in re.finditer(r"^\s*([0-9.e-]+)\s+\d+\s+([0-9.]+)\s", text, re.M):
        found[float(m.group(1))] = float(m.group(2))
    return found


def actuator_run(dt: float, repeats: int, fmi: int) -> tuple[float, int, float]:
    """Microseconds per step of Actuator.run on the default work cycle
    (tolerance 1e-6, every output read): the median and the minimum of the
    runs, and the steps."""
    motion, volts, _ = work_cycle_profiles()
    times = []
    with Actuator(tolerance=1e-6, fmi=fmi) as act:
        n = 0
        for _ in range(repeats):
            t0 = time.perf_counter()
            res = act.run(motion, volts, dt=dt)
            times.append(time.perf_counter() - t0)
            n = len(res) - 1
    return 1e6 * statistics.median(times) / n, n, 1e6 * min(times) / n


def fmu_calls_ns(steps: tuple[float, ...] = (1e-3, 1e-2), runs: int = 5) -> dict[float, float]:
    """The FMU's own cost of what Actuator.run asks of it per step (the
    four inputs set, fmi2DoStep, all 22 outputs read), from C: ns per step,
    the minimum of `runs` runs (the C driver's calls mode)."""
    import re

    exe = data_dir() / "bench_dostep"
    if not exe.exists():
        return {}

    def run(so: str, guid: str) -> dict[float, float]:
        found = {}
        for h in steps:
            out = subprocess.run([str(exe), so, guid, "calls", repr(h), str(runs)], capture_output=True, text=True,
                                 timeout=1800).stdout
            m = re.search(r"calls \S+ s steps: (\d+) ns", out)
            if m:
                found[h] = float(m.group(1))
        return found

    return _position_binary(run)


class python_step_loop:
    """Within it, runs step in the Python loop instead of libdeafilm's C
    loop (DEASIM_STEP_LOOP=python, inherited by worker processes): the
    harness as it was, for before-and-after figures."""

    def __enter__(self) -> None:
        import os

        self.saved = os.environ.get(STEP_LOOP_ENV)
        os.environ[STEP_LOOP_ENV] = "python"

    def __exit__(self, *exc: object) -> None:
        import os

        if self.saved is None:
            os.environ.pop(STEP_LOOP_ENV, None)
        else:
            os.environ[STEP_LOOP_ENV] = self.saved


def sweep_benchmark(runs: int = 100) -> list[str]:
    """ms per run of a `runs`-point Monte Carlo sweep of the thrust scenario
    (the frame's three stiffnesses drawn), on 2 worker processes and on 1,
    with the harness's C step loop and with the Python one."""
    import contextlib

    from deasim.tools.sweep import Spec, run_dask

    spec = Spec.from_dict({"scenario": "thrust", "vary": {f"frame.K{k}": {"normal": {"rel": 0.05}} for k in (1, 3)},
                           "samples": runs, "seed": 1, "summaries": ["on_thrust_mean_N", "on_thrust_band_N"]})
    lines = []
    for label, loop in (("C step loop", contextlib.nullcontext), ("Python step loop", python_step_loop)):
        for workers in (2, 1):
            with loop():
                t0 = time.perf_counter()
                rows = run_dask(spec, None, workers)
                seconds = time.perf_counter() - t0
            lines.append(f"  {len(rows)}-run sweep of the thrust scenario on {workers} worker(s), {label}: "
                         f"{1e3 * seconds / len(rows):.0f} ms per run ({seconds:.1f} s in all, cluster start-up "
                         "included)")
    return lines


def _sampled_table(dt: float) -> np.ndarray:
    """The default work cycle's inputs sampled every dt: no repeated-time
    rows, so the jumps of V_B and of a fall between two samples."""
    motion, volts, _ = work_cycle_profiles()
    grid = np.arange(0.0, motion.end_time + 0.5 * dt, dt)
    rows = [(t, volts.value(float(t)), *motion.state(float(t))) for t in grid]
    return np.array(rows, dtype=[("time", float), ("V_B", float), ("x", float), ("v", float), ("a", float)])


def fmpy_simulate(dt: float, repeats: int) -> tuple[float, int]:
    """Microseconds per step of fmpy.simulate_fmu fed the same inputs."""
    from fmpy import simulate_fmu

    signals = _sampled_table(dt)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        simulate_fmu(str(default_fmu_path()), stop_time=float(signals["time"][-1]), output_interval=dt,
                     input=signals, relative_tolerance=1e-6, output=["F_a", "F_f"], logger=_silent)
        times.append(time.perf_counter() - t0)
    return 1e6 * statistics.median(times) / (len(signals) - 1), len(signals) - 1


def fmpy_pairs(fmu: Path, windows: list[tuple[float, float, np.ndarray]], dt: float, rtol: float,
               params: dict[str, object], repeats: int) -> tuple[list[float], list[float], int]:
    """Stock fmpy's Co-Simulation and Model Exchange runs of one FMU fed the
    same tables (t0, t1, table) at output interval dt and tolerance rtol:
    each round runs CS then ME on every window, so that a pair sees the same
    machine; one round warms up.  Returns each counted round's CS and ME wall
    times over the windows, and ME's events (the times it recorded twice)."""
    from fmpy import read_model_description, simulate_fmu

    md = read_model_description(str(fmu))
    cs, me = [0.0] * repeats, [0.0] * repeats
    events = 0
    for r in range(-1, repeats):  # round -1 warms up
        for t0, t1, tab in windows:
            kw = dict(start_time=t0, stop_time=t1, output_interval=dt, input=tab, relative_tolerance=rtol,
                      start_values=params, output=["F_f"], model_description=md, logger=_silent)
            start = time.perf_counter()
            simulate_fmu(str(fmu), fmi_type="CoSimulation", **kw)
            t_cs = time.perf_counter() - start
            start = time.perf_counter()
            res = simulate_fmu(str(fmu), fmi_type="ModelExchange", **kw)
            t_me = time.perf_counter() - start
            if r < 0:
                events += int(np.sum(res["time"][1:] == res["time"][:-1]))
            else:
                cs[r] += t_cs
                me[r] += t_me
    return cs, me, events


def model_exchange_versus_co_simulation(repeats: int) -> list[str]:
    """Stock fmpy's Model Exchange run against its Co-Simulation run of the
    same FMU fed the same table (the default work cycle, sampled or with
    repeated-time rows at the switches): the medians of their wall times,
    the median of their ratio round by round, and the ME run's events."""
    motion, volts, _ = work_cycle_profiles()
    lines = []
    with Actuator() as act:
        for dt, rtol in ((1e-3, 1e-6), (1e-2, 1e-6), (1e-2, 1e-8)):
            for name, tab in (("sampled", _sampled_table(dt)), ("rows", act.input_table(motion, volts, dt=dt))):
                t_end = float(tab["time"][-1])
                cs, me, events = fmpy_pairs(default_fmu_path(), [(0.0, t_end, tab)], dt, rtol, {}, repeats)
                ratio = statistics.median(m / c for m, c in zip(me, cs))
                lines.append(f"  {name:7s} table, {dt * 1e3:2g} ms, rtol {rtol:g}: ME {statistics.median(me):6.2f} s, "
                             f"CS {statistics.median(cs):6.2f} s, ME/CS {ratio:4.2f} (median of {repeats} pairs); "
                             f"{events} events in {round(t_end / dt)} intervals")
    return lines


def twin_versus_fmu(dt: float, repeats: int, c_ns: float | None) -> str:
    """The scipy reference (the Python twin: solve_ivp, Radau) on the default
    work cycle at the FMU's default tolerance 1e-6, against the FMU on the
    same cycle and grid: through the C driver (its ns per doStep times the
    steps) and through deasim; with their worst disagreement."""
    from deasim.runtime.profiles import communication_grid
    from deasim.experiments.twin import Twin

    params = default_parameters()
    motion, volts, _ = work_cycle_profiles()
    grid = communication_grid(0.0, motion.end_time, dt, motion.breakpoints() + volts.breakpoints())
    t_twin, t_fmu = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        tw = Twin(params).run(motion, volts, grid, rtol=1e-6)
        t_twin.append(time.perf_counter() - t0)
    with Actuator(tolerance=1e-6) as act:
        for _ in range(repeats):
            t0 = time.perf_counter()
            res = act.run(motion, volts, grid=grid)
            t_fmu.append(time.perf_counter() - t0)
    worst = max(float(np.max(np.abs(tw[n] - res[n]))) / max(float(np.ptp(res[n])), 1e-300) for n in tw)
    twin_s, fmu_s = statistics.median(t_twin), statistics.median(t_fmu)
    steps = len(grid) - 1
    line = (f"  scipy twin (Radau, rtol 1e-6) {twin_s:.3f} s for the {steps} steps of {dt:g} s;"
            f" the FMU through deasim {fmu_s:.3f} s: {twin_s / fmu_s:.0f} x faster")
    if c_ns:
        line += f"; from C ({c_ns:.0f} ns per doStep) {twin_s / (c_ns * 1e-9 * steps):.0f} x faster"
    return line + f"; worst disagreement {worst:.2g} of range"


def fit_benchmark() -> None:
    """The acceptance-size fit of issue 5: ramp-hold tests at 10 and 1 mm/s to
    fit, 50 Hz, noise 0.05 N; prints the time and the number of FMU runs."""
    from deasim.tools.fit import Measurement, fit_film
    from deasim.runtime.profiles import VoltageProfile
    from deasim.experiments.scenarios import MM, ramp_hold_motion

    true = {"ogden.mu1": 90000.0, "ogden.alpha1": 1.9, "ogden.mu2": 10.0, "ogden.alpha2": 6.2,
            "prony.c1": 0.35, "prony.nu1": 1.0, "prony.c2": 0.42, "prony.nu2": 0.1}
    rng = np.random.default_rng(2026)
    data = []
    for s in (10, 1):
        motion = ramp_hold_motion(s * MM)
        t = np.arange(0.0, motion.end_time, 0.02)
        with Actuator(tolerance=1e-10, **{"frame.enabled": False}, **true) as act:
            F = act.run(motion, VoltageProfile(0.0), grid=t, outputs=["F_f"])["F_f"]
        x = np.array([motion.state(float(tt))[0] for tt in t])
        data.append(Measurement(f"rh{s}", t, x, np.zeros(t.size), F + rng.normal(0, 0.05, t.size)))
    res = fit_film(data[0], data[1])
    print(f"  fit of 8 constants on 2 ramp-hold tests ({sum(m.t.size for m in data)} samples), C step loop: "
          f"{res.seconds:.1f} s, {res.fmu_runs} FMU runs ({1e3 * res.seconds / res.fmu_runs:.1f} ms per run on 2 cores)")
    for name, seconds in res.stages.items():
        print(f"    {seconds:6.2f} s  {name}")
    with python_step_loop():
        before = fit_film(data[0], data[1])
    print(f"  the same fit, Python step loop: {before.seconds:.1f} s, {before.fmu_runs} FMU runs "
          f"({1e3 * before.seconds / before.fmu_runs:.1f} ms per run); the same constants: "
          f"{before.values == res.values}")


def _silent(*args: object) -> None:
    """fmpy logger that drops the FMU's messages (the cycle's lost-tension warnings)."""


def main(args: argparse.Namespace) -> int:
    repeats = max(1, int(getattr(args, "repeats", 5)))
    print(f"machine: {machine()}")
    print("\n== C driver (dlopen, no Python between steps)")
    c_text = c_driver(max(repeats, 3)).rstrip()
    print(c_text)
    c_ns = c_ns_per_step(c_text)
    print("\n== callgrind: instructions inside fmi2DoStep (deterministic)")
    cg_text, _ = callgrind_per_step()
    print(cg_text)
    print("\n== callgrind, every doStep on its own: the worst step (a real-time target pays for it)")
    print("\n".join(step_cost_report()))
    print("\n== callgrind, every doStep of a voltage jump at rest and back")
    print("\n".join(jump_report()))
    print("\n== callgrind, every doStep of the load FMU (its impacts at the stop)")
    print("\n".join(load_step_report()))
    print("\n== wall time of each doStep, the minimum of five runs per step (C driver)")
    print("\n".join(wall_report()))
    print("\n== through Python: Actuator.run on the default work cycle, tolerance 1e-6, every output")
    calls = fmu_calls_ns()
    for dt, ns in calls.items():
        print(f"  the FMU's own calls per step (set 4 inputs, doStep, get 22 outputs; C, minimum of 5), "
              f"dt = {dt:g} s: {1e-3 * ns:.2f} us")
    for fmi in (2, 3):
        for dt in (1e-3, 1e-2):
            us, n, best = actuator_run(dt, max(repeats, 5), fmi)
            own = calls.get(dt)
            over = f"; {best - 1e-3 * own:5.2f} us over the FMU's own calls" if own else ""
            print(f"  FMI {fmi}, dt = {dt:g} s: minimum {best:6.2f} us/step, median {us:6.2f}{over} ({n} steps)")
    for dt in (1e-3, 1e-2):
        us, n = fmpy_simulate(dt, max(1, repeats // 2))
        print(f"  fmpy.simulate_fmu (for comparison), dt = {dt:g} s: {us:8.2f} us/step ({n} steps)")
    print("\n== stock fmpy: Model Exchange against Co-Simulation on the same table (default work cycle, FMI 2)")
    print("\n".join(model_exchange_versus_co_simulation(max(1, min(repeats, 3)))))
    print("\n== the FMU against the scipy reference of the same cycle")
    print(twin_versus_fmu(1e-3, max(1, min(repeats, 3)), c_ns.get(1e-3)))
    if getattr(args, "sweep", True):
        print("\n== sweeps (deasim sweep on Dask)")
        print("\n".join(sweep_benchmark()))
    if getattr(args, "fit", False):
        print("\n== film identification (python -m deasim fit) at the acceptance size")
        fit_benchmark()
    return 0
