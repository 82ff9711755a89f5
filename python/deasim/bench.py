"""Benchmarks of the FMU on the default work cycle: numbers printed, never
asserted.  `python -m deasim bench`."""

from __future__ import annotations

import argparse
import platform
import statistics
import subprocess
import time
from pathlib import Path

import numpy as np

from deasim.actuator import Actuator
from deasim.resources import data_dir, default_fmu_path, default_parameters
from deasim.scenarios import work_cycle_profiles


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


def callgrind_per_step(steps: tuple[float, ...] = (1e-3, 1e-2, 0.1)) -> str:
    """Instructions per fmi2DoStep from callgrind (deterministic, unlike
    times on a shared machine): the C driver on the packaged FMU's binary,
    the default 6 kV cycle at tolerance 1e-6, counting inside fmi2DoStep."""
    import os
    import re
    import shutil
    import tempfile

    from fmpy import extract, read_model_description

    exe = data_dir() / "bench_dostep"
    if shutil.which("valgrind") is None or not exe.exists():
        return "(callgrind: valgrind or the C driver is missing; ./build.sh bench installs valgrind)"
    fmu = default_fmu_path()
    unzipped = extract(str(fmu))
    lines = []
    try:
        so = Path(unzipped) / "binaries" / "linux64" / "ConstantForceDEA.so"
        guid = read_model_description(str(fmu)).guid
        for h in steps:
            with tempfile.TemporaryDirectory() as tmp:
                out_file = os.path.join(tmp, "cg.out")
                run = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out_file}",
                                      "--toggle-collect=fmi2DoStep", str(exe), str(so), guid, "1", "1e-6", "5",
                                      repr(h)], capture_output=True, text=True, timeout=1800)
                total = re.search(r"Collected : (\d+)", run.stderr)
                n = re.search(r"^\s*\S+\s+(\d+)\s", run.stdout, re.M)
                if not (total and n):
                    lines.append(f"  {h:g} s steps: callgrind gave no count ({run.stderr[-200:]})")
                    continue
                lines.append(f"  {h:g} s steps: {int(total.group(1)) / int(n.group(1)):,.0f} instructions per "
                             f"fmi2DoStep ({int(n.group(1))} steps)")
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    return "\n".join(lines)


def fmpy_low_level(dt: float, repeats: int) -> tuple[float, int]:
    """Microseconds per step of deasim's step loop (fmpy's ctypes bindings:
    SetReal, DoStep, GetReal of every output each step)."""
    motion, volts, _ = work_cycle_profiles()
    times = []
    with Actuator(tolerance=1e-6) as act:
        n = 0
        for _ in range(repeats):
            t0 = time.perf_counter()
            res = act.run(motion, volts, dt=dt)
            times.append(time.perf_counter() - t0)
            n = len(res) - 1
    return 1e6 * statistics.median(times) / n, n


def fmpy_simulate(dt: float, repeats: int) -> tuple[float, int]:
    """Microseconds per step of fmpy.simulate_fmu fed the same inputs."""
    from fmpy import simulate_fmu

    motion, volts, _ = work_cycle_profiles()
    t_end = motion.end_time
    grid = np.arange(0.0, t_end + 0.5 * dt, dt)
    rows = []
    for t in grid:
        x, v, a = motion.state(float(t))
        rows.append((t, volts.value(float(t)), x, v, a))
    signals = np.array(rows, dtype=[("time", float), ("V_B", float), ("x", float), ("v", float), ("a", float)])
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        simulate_fmu(str(default_fmu_path()), stop_time=t_end, output_interval=dt, input=signals,
                     relative_tolerance=1e-6, output=["F_a", "F_f"], logger=_silent)
        times.append(time.perf_counter() - t0)
    return 1e6 * statistics.median(times) / (len(grid) - 1), len(grid) - 1


def twin_versus_fmu(dt: float, repeats: int) -> tuple[float, float, float]:
    """Wall time of the scipy twin and of the FMU (deasim loop) on the same
    work cycle and grid, and their worst disagreement (fraction of range)."""
    from deasim.profiles import communication_grid
    from deasim.twin import Twin

    params = default_parameters()
    motion, volts, _ = work_cycle_profiles()
    grid = communication_grid(0.0, motion.end_time, dt, motion.breakpoints() + volts.breakpoints())
    t_twin, t_fmu = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        tw = Twin(params).run(motion, volts, grid)
        t_twin.append(time.perf_counter() - t0)
    with Actuator(tolerance=1e-10) as act:
        for _ in range(repeats):
            t0 = time.perf_counter()
            res = act.run(motion, volts, grid=grid)
            t_fmu.append(time.perf_counter() - t0)
    worst = max(float(np.max(np.abs(tw[n] - res[n]))) / max(float(np.ptp(res[n])), 1e-300) for n in tw)
    return statistics.median(t_twin), statistics.median(t_fmu), worst


def fit_benchmark() -> None:
    """The acceptance-size fit of issue 5: ramp-hold tests at 10 and 1 mm/s to
    fit, 50 Hz, noise 0.05 N; prints the time and the number of FMU runs."""
    from deasim.fit import Measurement, fit_film
    from deasim.profiles import VoltageProfile
    from deasim.scenarios import MM, ramp_hold_motion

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
    print(f"  fit of 8 constants on 2 ramp-hold tests ({sum(m.t.size for m in data)} samples): {res.seconds:.1f} s, "
          f"{res.fmu_runs} FMU runs ({1e3 * res.seconds / res.fmu_runs:.1f} ms per run on 2 cores)")
    for name, seconds in res.stages.items():
        print(f"    {seconds:6.2f} s  {name}")


def _silent(*args: object) -> None:
    """fmpy logger that drops the FMU's messages (the cycle's lost-tension warnings)."""


def main(args: argparse.Namespace) -> int:
    repeats = max(1, int(getattr(args, "repeats", 5)))
    print(f"machine: {machine()}")
    print("\n== C driver (dlopen, no Python between steps)")
    print(c_driver(max(repeats, 3)).rstrip())
    print("\n== callgrind: instructions inside fmi2DoStep (deterministic)")
    print(callgrind_per_step())
    print("\n== through Python (default work cycle, tolerance 1e-6, median of runs)")
    for dt in (1e-3, 1e-2):
        us, n = fmpy_low_level(dt, repeats)
        print(f"  deasim step loop over fmpy's bindings, dt = {dt:g} s: {us:8.2f} us/step ({n} steps)")
    for dt in (1e-3, 1e-2):
        us, n = fmpy_simulate(dt, max(1, repeats // 2))
        print(f"  fmpy.simulate_fmu,                     dt = {dt:g} s: {us:8.2f} us/step ({n} steps)")
    print("\n== Python twin (scipy solve_ivp, Radau, rtol 1e-11) against the FMU (tolerance 1e-10), same cycle, dt = 0.01 s")
    t_twin, t_fmu, worst = twin_versus_fmu(0.01, max(1, min(repeats, 3)))
    print(f"  twin {t_twin:.3f} s, FMU through deasim {t_fmu:.3f} s: the FMU is {t_twin / t_fmu:.0f} x faster;"
          f" outputs agree to {worst:.2g} of their range")
    if getattr(args, "fit", False):
        print("\n== film identification (python -m deasim fit) at the acceptance size")
        fit_benchmark()
    return 0
