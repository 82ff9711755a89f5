"""The wheel a user installs: its name and platform tag, its contents (every
FMU the build makes, the C benchmark driver, the default parameters and the
references as package data), and an install into a fresh venv outside the
repository, dependencies from the registry, used from an empty folder:
`deasim run work-cycle`, a script with Actuator and one with
LoadActuator, the FMU override and its errors, and `deasim sweep` naming the
extra it needs."""

from __future__ import annotations

import os
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DIST = REPO / "build" / "dist"
FMUS = tuple(line.split()[0] for line in (REPO / "fmu_src" / "models.txt").read_text().splitlines()
             if line.strip() and not line.startswith("#"))  # the one list of models


def the_wheel() -> Path:
    wheels = sorted(DIST.glob("deasim-*-py3-none-linux_x86_64.whl"))
    assert len(wheels) == 1, f"expected one wheel in {DIST} (./build.sh builds it): {wheels}"
    return wheels[0]


def test_the_wheel_carries_every_fmu_and_the_defaults():
    wheel = the_wheel()
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
        for model in FMUS:
            for suffix in (".fmu", "-fmi3.fmu"):
                built = REPO / "build" / f"{model}{suffix}"
                packed = f"deasim/data/{model}{suffix}"
                assert packed in names, packed
                assert z.read(packed) == built.read_bytes(), f"{packed} is not the FMU the build made"
        assert "deasim/data/parameters.json" in names and "deasim/data/bench_dostep" in names
        # the one list of models, which deasim.runtime.resources.shipped_models reads
        assert z.read("deasim/data/models.txt") == (REPO / "fmu_src" / "models.txt").read_bytes()
        assert {f"deasim/data/reference/{n}.csv" for n in ("work-cycle", "ramp-hold", "thrust")} <= names
        meta = z.read(next(n for n in names if n.endswith("dist-info/METADATA"))).decode()
    requires = [line.split(":", 1)[1].strip() for line in meta.splitlines() if line.startswith("Requires-Dist:")]
    core = sorted(r.split(">")[0].split("=")[0].split("[")[0].strip() for r in requires if "extra ==" not in r)
    assert core == ["fmpy", "matplotlib", "numpy", "scipy", "tqdm"], core
    assert any("dask" in r and 'extra == "sweep"' in r for r in requires)
    assert any("pyarrow" in r and 'extra == "sweep"' in r for r in requires)
    print(f"{wheel.name}: {wheel.stat().st_size / 1e6:.2f} MB, {len(names)} files")


SCRIPT = """
import sys
from deasim import Actuator, MotionProfile, VoltageProfile
from deasim.runtime.load import LoadActuator
motion = MotionProfile(0.014).move(0.036, v_max=0.8e-3, accel=1.6e-3)
with Actuator(**{"elec.R_E": 2e5}) as act:
    res = act.run(motion, VoltageProfile(0.0).set(0.0, 6000.0), dt=0.05)
with LoadActuator(**{"load.k": 100.0, "load.x0": 0.033}) as load:
    free = load.run(1.0, voltage=6000.0, dt=1e-3)
import matplotlib.pyplot as plt
plt.plot(res["x"] * 1e3, res["F_a"])
plt.savefig("script.png")
print("F_a", res["F_a"][-1], "x", free["x"][-1], act.fmu_path)
assert "site-packages" in str(act.fmu_path)
"""


@pytest.mark.skipif(os.environ.get("DEASIM_SKIP_INSTALL_TEST") == "1", reason="DEASIM_SKIP_INSTALL_TEST=1")
def test_the_wheel_installs_in_a_fresh_venv_and_works_from_an_empty_folder(tmp_path):
    wheel = the_wheel()
    t0 = time.perf_counter()
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, capture_output=True, timeout=300)
    py, deasim = venv / "bin" / "python", venv / "bin" / "deasim"
    # --no-compile: the dependencies' modules are compiled when first imported,
    # not all ahead (which shows nothing about the wheel)
    pip = subprocess.run([str(py), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--no-compile",
                          str(wheel)],
                         capture_output=True, text=True, timeout=1200)
    assert pip.returncode == 0, pip.stdout + pip.stderr
    t_install = time.perf_counter() - t0
    work = tmp_path / "empty"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith(("DEASIM_", "PYTHONPATH", "VIRTUAL_ENV"))}
    env["MPLBACKEND"] = "Agg"

    def run(*args: str, **kw) -> subprocess.CompletedProcess:
        return subprocess.run(list(args), cwd=work, capture_output=True, text=True, timeout=600, env=env | kw)

    r = run(str(deasim), "run", "work-cycle", "--out", "out/", "--quiet")
    assert r.returncode == 0, r.stderr
    assert (work / "out" / "work-cycle.csv").stat().st_size > 0 and list((work / "out").glob("work-cycle*.png"))
    # (the demo's claims are checked once, from the repository: test_seed_claims.py's C4)
    r = run(str(py), "-c", SCRIPT)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("F_a") and (work / "script.png").stat().st_size > 10_000
    # the FMU override, and a missing one named
    own = work / "mine.fmu"
    own.write_bytes((REPO / "build" / "ConstantForceDEA.fmu").read_bytes())
    r = run(str(deasim), "--fmu", str(own), "run", "step-response", "--out", "own/", "--quiet")
    assert r.returncode == 0, r.stderr
    r = run(str(deasim), "run", "step-response", "--out", "own/", "--quiet", DEASIM_FMU=str(work / "none.fmu"))
    assert r.returncode == 2 and "none.fmu (from $DEASIM_FMU) does not exist" in r.stderr
    # the sweep needs its extra, and says so
    spec = work / "spec.json"
    spec.write_text('{"scenario": "thrust", "vary": {"elec.R_E": [1e5, 2e5]}, "summaries": ["band_N"]}')
    r = run(str(deasim), "sweep", str(spec), "--out", "sw/")
    assert r.returncode == 2 and "pip install 'deasim[sweep]'" in r.stderr, r.stderr
    print(f"install {t_install:.1f} s, whole test {time.perf_counter() - t0:.1f} s")
