"""Every FMU is a source FMU (issue 30, item 6): sources/ holds the C of the
FMU and the CVODE subset it links, and the build description its standard
defines names every file (FMI 2.0.4 section 2.3: the SourceFiles of the
model description; FMI 3.0 section 2.5: sources/buildDescription.xml).

Compiled from that description alone, with a plain `cc -std=c11` and the FMI
headers an importer provides, each FMU runs bit for bit as its shipped Linux
binary: the default work cycle for the position FMU, every output at its
defaults for the others (bench/run_cycle.c's digest of every output's bits at
every 1 ms step).  fmpy's own source-FMU compilation (fmpy.build, CMake)
builds the FMI 2 position FMU, which then runs the work cycle in fmpy bit
for bit as the shipped one."""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from deasim.runtime.resources import POSITION_MODEL, default_fmu_path, shipped_models

ROOT = Path(__file__).resolve().parents[2]
DATA = default_fmu_path().parent
RUN_CYCLE = ROOT / "build" / "run_cycle"
FLAGS = ["-std=c11", "-O2", "-ffp-contract=off", "-fPIC"]
# what run_cycle digests of the other models at their defaults (bench/run_cycle.c "any")
OTHER_OUTPUTS = {"ConstantForceDEA_Load": ("1.0", "101", "102", "106", "161", "162", "163", "166", "170"),
                 "LoadSpringDamper": ("1.0", "101", "102", "103")}

pytestmark = [pytest.mark.skipif(os.environ.get("DEA_SUNDIALS") == "debian",
                                 reason="DEA_SUNDIALS=debian: the FMUs carry no sources"),
              pytest.mark.xdist_group("source-fmu")]


def fmi_headers() -> str:
    """The FMI headers the project's build uses (an importer's own)."""
    match = re.search(r"^FMI_HEADERS_DIR:PATH=(.*)$", (ROOT / "build" / "CMakeCache.txt").read_text(), re.M)
    assert match, "./build.sh configures build/ first"
    return match.group(1)


def described_sources(unzipped: Path, v: int) -> list[str]:
    """The C files the FMU's build description names, relative to sources/."""
    if v == 3:
        root = ET.parse(unzipped / "sources" / "buildDescription.xml").getroot()
        return [e.get("name") for e in root.iter("SourceFile")]
    root = ET.parse(unzipped / "modelDescription.xml").getroot()
    cs = [e.get("name") for e in root.findall("CoSimulation/SourceFiles/File")]
    me = [e.get("name") for e in root.findall("ModelExchange/SourceFiles/File")]
    assert cs == me, "both interfaces name the same files"
    return cs


@pytest.fixture(scope="module")
def object_cache(tmp_path_factory) -> Path:
    """Objects by the hash of their source file: every FMU carries the same
    CVODE subset, compiled once."""
    return tmp_path_factory.mktemp("objects")


def compile_from_description(fmu: Path, v: int, into: Path, cache: Path) -> tuple[Path, str]:
    """The FMU's binary from its sources and build description alone; the
    instantiation token."""
    with zipfile.ZipFile(fmu) as z:
        z.extractall(into)
    names = described_sources(into, v)
    assert names and all((into / "sources" / n).is_file() for n in names), "every named file is in sources/"
    objects = []
    for name in names:
        source = into / "sources" / name
        digest = hashlib.sha256(source.read_bytes()).hexdigest()[:16]
        shared = name.startswith("sundials_src/")  # the same in every FMU: compiled once
        obj = (cache if shared else into) / f"{Path(name).stem}-{digest}.o"
        if not obj.exists():
            subprocess.run(["cc", *FLAGS, "-I", str(into / "sources"), "-I", fmi_headers(), "-c", str(source),
                            "-o", str(obj)], check=True, capture_output=True, text=True)
        objects.append(str(obj))
    binary = into / "rebuilt.so"
    subprocess.run(["cc", "-shared", "-Wl,--no-undefined", "-o", str(binary), *objects, "-lm"], check=True,
                   capture_output=True, text=True)
    md = read_model_description(str(into))
    return binary, md.guid


def shipped_binary(model: str, v: int, into: Path) -> Path:
    """The shipped Linux binary of the FMU unzipped into `into`."""
    return into / "binaries" / ("linux64" if v == 2 else "x86_64-linux") / f"{model}.so"


@pytest.mark.parametrize("v", [2, 3])
@pytest.mark.parametrize("model", shipped_models())
def test_compiled_from_its_build_description_the_fmu_runs_bit_for_bit_as_shipped(model, v, tmp_path, object_cache):
    fmu = DATA / (f"{model}.fmu" if v == 2 else f"{model}-fmi3.fmu")
    rebuilt, token = compile_from_description(fmu, v, tmp_path, object_cache)
    extra = OTHER_OUTPUTS.get(model)
    args = ["any", *extra] if extra else []
    runs = [subprocess.run([str(RUN_CYCLE), str(v), str(binary), token, *args], capture_output=True, text=True,
                           timeout=600) for binary in (rebuilt, shipped_binary(model, v, tmp_path))]
    for r in runs:
        assert r.returncode == 0, r.stderr
    assert runs[0].stdout.startswith("digest ") and runs[0].stdout == runs[1].stdout, (runs[0].stdout, runs[1].stdout)


def test_fmpys_own_source_build_runs_the_work_cycle_bit_for_bit(tmp_path):
    from fmpy.build import build_platform_binary

    from deasim.experiments.scenarios import work_cycle_profiles
    from deasim.runtime.profiles import communication_grid

    if shutil.which("cmake") is None:
        pytest.skip("fmpy's source build needs CMake")
    shipped = DATA / f"{POSITION_MODEL}.fmu"
    unzipped = tmp_path / "unzipped"
    with zipfile.ZipFile(shipped) as z:
        z.extractall(unzipped)
    shutil.rmtree(unzipped / "binaries")
    (tmp_path / "build").mkdir()
    build_platform_binary(unzipped, tmp_path / "build")
    rebuilt = tmp_path / "rebuilt.fmu"
    with zipfile.ZipFile(rebuilt, "w") as z:
        for f in unzipped.rglob("*"):
            z.write(f, f.relative_to(unzipped).as_posix())
    motion, volts, _ = work_cycle_profiles()
    grid = communication_grid(0.0, motion.end_time, 0.01, motion.breakpoints() + volts.breakpoints())
    table = np.array([(t, volts.value(t), *motion.state(t)) for t in grid],
                     dtype=[("time", float), ("V_B", float), ("x", float), ("v", float), ("a", float)])
    outputs = ["F_a", "F_f", "q", "i_B", "E_B", "W_em"]
    results = [simulate_fmu(str(f), fmi_type="CoSimulation", stop_time=float(grid[-1]), output_interval=0.01,
                            input=table, output=outputs) for f in (rebuilt, shipped)]
    for name in outputs:
        assert np.array_equal(results[0][name], results[1][name]), name
