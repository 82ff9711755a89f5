"""Runs examples/realtime/position_control_1khz.c (built by ./build.sh as
build/position_control_1khz) on the packaged load FMU's Linux binary: the
equilibrium voltage V0 at the set point from deasim, then the controller at
a fixed 1 kHz with its report of each step's cost against the deadline.

    .venv/bin/python examples/realtime/run_position_control_1khz.py [--no-wait] [--csv FILE]
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

from fmpy import extract, read_model_description

from deasim.experiments.load_scenarios import film_params, quasi_static_force
from deasim.experiments.scenarios import MM
from deasim.runtime.actuator import Actuator
from deasim.runtime.load import LoadActuator
from deasim.runtime.resources import LOAD_MODEL, fmu_path

ROOT = Path(__file__).resolve().parents[2]


def equilibrium_voltage(x_set: float = 25 * MM, F0: float = 1.5, V_max: float = 6000.0) -> float:
    """The voltage at which the film and the frame hold the load at x_set
    (as the scenario computes it)."""
    from scipy.optimize import brentq

    with LoadActuator() as act, act.overridden({"load.F0": F0, "load.c": 3.0, "x_start": x_set}):
        film = film_params(act)
        with Actuator(tolerance=1e-9) as pos:
            return float(brentq(lambda V: quasi_static_force(V, x_set, film, pos) - F0, 0.0, V_max, xtol=1e-6))


def main(argv: list[str]) -> int:
    exe = ROOT / "build" / "position_control_1khz"
    if not exe.exists():
        print(f"{exe} is missing: ./build.sh builds it", file=sys.stderr)
        return 1
    fmu = fmu_path(None, LOAD_MODEL, 2)
    with tempfile.TemporaryDirectory() as tmp:
        unzipped = Path(extract(str(fmu), unzipdir=tmp))
        so = unzipped / "binaries" / "linux64" / f"{LOAD_MODEL}.so"
        token = read_model_description(str(fmu)).guid
        return subprocess.run([str(exe), str(so), token, repr(equilibrium_voltage()), *argv]).returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
