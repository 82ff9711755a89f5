"""One FMU file for every platform: each of the six files carries its
standard's binaries (FMI 2: linux64, win64; FMI 3: x86_64-linux,
x86_64-windows, aarch64-linux), each binary exports exactly its standard's
functions and needs nothing beyond the operating system, fmpy validates every
file, and each binary of the position FMU runs the default 6 kV work cycle on
its platform (natively, under wine64, under qemu-aarch64) with the portable
driver bench/run_cycle.c built for that platform.

Agreement with the native x86_64 run: the Linux binaries (x86_64 and aarch64)
are bit for bit the same over all 56,000 steps and 22 outputs (the digest of
every output's bits): the code is compiled as ISO C11 and SUNDIALS with
-ffp-contract=off, so no target fuses a multiply and an add, and glibc's
libm is the same on both.  The Windows binary calls msvcrt's libm (exp, log,
pow, acos), whose last bits differ from glibc's; CVODE's step-size control
carries those into its steps, and the outputs agree to WINDOWS_BOUND of
their values, or of their largest magnitude over the run where that is
more (the charge and the current long after the voltage is off are
rounding noise of order 1e-34 C and 1e-30 A: their last bits are not a
property of the platform).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest

from deasim.runtime.resources import default_fmu_path, shipped_models

ROOT = Path(__file__).resolve().parents[2]
DATA = default_fmu_path().parent
MODELS = shipped_models()  # fmu_src/models.txt
PLATFORMS = {2: ("linux64", "win64"), 3: ("x86_64-linux", "x86_64-windows", "aarch64-linux")}
WINDOWS_BOUND = 1e-8

FALLBACK = os.environ.get("DEA_SUNDIALS") == "debian"  # native binaries only
pytestmark = pytest.mark.skipif(FALLBACK, reason="DEA_SUNDIALS=debian builds the native binaries only")

WINE = shutil.which("wine64") or ("/usr/lib/wine/wine64" if Path("/usr/lib/wine/wine64").exists() else None)
RUNNERS = {  # platform: (the driver built for it, how it is started)
    "x86_64-linux": (ROOT / "build" / "run_cycle", []),
    "linux64": (ROOT / "build" / "run_cycle", []),
    "x86_64-windows": (ROOT / "build-x86_64-windows" / "run_cycle.exe", [WINE]),
    "win64": (ROOT / "build-x86_64-windows" / "run_cycle.exe", [WINE]),
    "aarch64-linux": (ROOT / "build-aarch64-linux" / "run_cycle", ["qemu-aarch64", "-L", "/usr/aarch64-linux-gnu"]),
}


def fmu_file(model: str, v: int) -> Path:
    return DATA / (f"{model}.fmu" if v == 2 else f"{model}-fmi3.fmu")


def extract_binary(fmu: Path, platform: str, into: Path) -> Path:
    with zipfile.ZipFile(fmu) as z:
        names = [n for n in z.namelist() if n.startswith(f"binaries/{platform}/") and not n.endswith("/")]
        assert len(names) == 1, (fmu.name, platform, names)
        z.extract(names[0], into)
        return into / names[0]


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("v", [2, 3])
def test_every_file_carries_its_standards_platforms(model, v):
    with zipfile.ZipFile(fmu_file(model, v)) as z:
        platforms = {n.split("/")[1] for n in z.namelist() if n.startswith("binaries/") and n.count("/") == 2
                     and not n.endswith("/")}
    assert platforms == set(PLATFORMS[v])


def exported_and_needed(binary: Path) -> tuple[set[str], set[str]]:
    """Exported function names and the shared libraries a binary needs."""
    if binary.suffix == ".dll":
        out = subprocess.run(["x86_64-w64-mingw32-objdump", "-p", str(binary)], capture_output=True, text=True,
                             check=True).stdout
        needed = set(re.findall(r"DLL Name: (\S+)", out))
        table = out.split("[Ordinal/Name Pointer] Table")[1] if "[Ordinal/Name Pointer] Table" in out else ""
        exported = set(re.findall(r"\]\s+(fmi[23]\w+)", table))
        return exported, needed
    tool = "aarch64-linux-gnu-readelf" if "aarch64" in str(binary) else "readelf"
    dyn = subprocess.run([tool, "-d", str(binary)], capture_output=True, text=True, check=True).stdout
    needed = set(re.findall(r"Shared library: \[([^\]]+)\]", dyn))
    syms = subprocess.run([tool, "--dyn-syms", "-W", str(binary)], capture_output=True, text=True, check=True).stdout
    exported = {line.split()[-1] for line in syms.splitlines()
                if " FUNC " in line and " GLOBAL " in line and " UND " not in line}
    return exported, needed


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("v", [2, 3])
def test_each_binary_exports_its_standard_and_needs_only_the_system(model, v, tmp_path):
    from test_fmu_package import FMI2_FUNCTIONS
    from test_one_core_four_interfaces import FMI3_FUNCTIONS

    want = set(FMI2_FUNCTIONS if v == 2 else FMI3_FUNCTIONS)
    for platform in PLATFORMS[v]:
        binary = extract_binary(fmu_file(model, v), platform, tmp_path)
        exported, needed = exported_and_needed(binary)
        assert exported == want, (platform, sorted(exported ^ want))
        if binary.suffix == ".dll":
            # the Windows system's DLLs only: no libgcc, libwinpthread or libstdc++
            assert {n.lower() for n in needed} <= {"kernel32.dll", "msvcrt.dll"}, (platform, needed)
        else:
            assert all(re.match(r"lib(c|m)\.so\.6$|ld-linux", n) for n in needed), (platform, needed)


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("v", [2, 3])
def test_fmpy_validates_every_file(model, v):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(fmu_file(model, v)))
    assert problems == [], problems


# the other two models at their default inputs: the outputs compared, over
# (s) the load FMU's platform released at its start until just before it
# reaches the stop (its impacts would turn the last bits of msvcrt's libm
# into other event times), the spring-damper's second at rest
OTHER_OUTPUTS = {"ConstantForceDEA_Load": [101, 102, 106, 161, 162, 163, 166, 170],
                 "LoadSpringDamper": [101, 102, 103]}
OTHER_SECONDS = {"ConstantForceDEA_Load": 0.01, "LoadSpringDamper": 1.0}
# the load FMU's platform is a state CVODE integrates: msvcrt's last bits
# change its sequence of steps, and its
# Windows run agrees at the scale of the tolerance, 10 rtol (rtol = 1e-6)
WINDOWS_BOUND_LOAD = 1e-5


def run(platform: str, v: int, binary: Path, token: str, outputs: list[int] | None = None,
        seconds: float = 1.0) -> dict:
    driver, prefix = RUNNERS[platform]
    assert driver.exists(), f"{driver} is missing: ./build.sh builds it"
    assert all(prefix), f"no runner for {platform}: ./build.sh test installs wine64 and qemu-user"
    env = dict(os.environ, WINEDEBUG="-all")
    extra = ["any", str(seconds), *map(str, outputs)] if outputs else []
    out = subprocess.run([*prefix, str(driver), str(v), str(binary), token, *extra], capture_output=True,
                         text=True, timeout=600, env=env)
    assert out.returncode == 0, (platform, out.stdout, out.stderr[-2000:])
    lines = out.stdout.splitlines()
    digest = re.search(r"digest (\w+)", out.stdout).group(1)
    row = lines[1] if outputs else lines[2]
    values = dict(zip(row.split()[::2], map(float, row.split()[1::2])))
    peak_row = next(line for line in lines if line.startswith("peak ")).split()[1:]
    peaks = dict(zip(peak_row[::2], map(float, peak_row[1::2])))
    return {"digest": digest, "values": values, "peaks": peaks, "solver": lines[-1]}


def agree(platform: str, got: dict, native: dict, bound: float = WINDOWS_BOUND) -> None:
    if "windows" in platform or platform == "win64":
        for name, value in native["values"].items():
            scale = max(native["peaks"][name], got["peaks"][name])
            assert got["values"][name] == pytest.approx(value, rel=bound, abs=bound * scale + 1e-300), name
    else:
        assert got["digest"] == native["digest"], "not bit for bit the native run"
        assert got["values"] == native["values"]


@pytest.fixture(scope="module")
def native(tmp_path_factory) -> dict:
    from fmpy import read_model_description

    tmp = tmp_path_factory.mktemp("native")
    fmu = fmu_file("ConstantForceDEA", 2)
    token = read_model_description(str(fmu)).guid
    return {"token": token, **run("linux64", 2, extract_binary(fmu, "linux64", tmp), token)}


@pytest.mark.parametrize("v,platform", [(2, "win64"), (3, "x86_64-linux"), (3, "x86_64-windows"),
                                        (3, "aarch64-linux")])
def test_each_binary_runs_the_work_cycle_on_its_platform_as_the_native_one(native, v, platform, tmp_path):
    binary = extract_binary(fmu_file("ConstantForceDEA", v), platform, tmp_path)
    got = run(platform, v, binary, native["token"])
    print(f"{platform} (FMI {v}): digest {got['digest']} (native {native['digest']}); {got['solver']}")
    agree(platform, got, native)


@pytest.mark.parametrize("model", list(OTHER_OUTPUTS))
@pytest.mark.parametrize("v", [2, 3])
def test_the_other_models_binaries_run_on_their_platforms_as_the_native_ones(model, v, tmp_path):
    from fmpy import read_model_description

    fmu = fmu_file(model, v)
    md = read_model_description(str(fmu))
    token = md.guid if v == 2 else md.instantiationToken
    native_platform = PLATFORMS[v][0]
    native = run(native_platform, v, extract_binary(fmu, native_platform, tmp_path / "native"), token,
                 OTHER_OUTPUTS[model], OTHER_SECONDS[model])
    for platform in PLATFORMS[v][1:]:
        got = run(platform, v, extract_binary(fmu, platform, tmp_path / platform), token, OTHER_OUTPUTS[model],
                  OTHER_SECONDS[model])
        print(f"{model} {platform} (FMI {v}): digest {got['digest']} (native {native['digest']}); {got['solver']}")
        agree(platform, got, native, WINDOWS_BOUND_LOAD if model == "ConstantForceDEA_Load" else WINDOWS_BOUND)
