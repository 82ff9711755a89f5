"""The command line's conventions (issue 30): the global options are taken
before the command or after it, usage errors exit with status 2 and
failures with 1, in one line, with a traceback only under --debug."""

from __future__ import annotations

import subprocess
import sys

import pytest

from deasim.cli import build_parser


def deasim(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "deasim", *args], capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("argv", [["--fmu", "a.fmu", "--fmi", "3", "--interface", "me", "run", "thrust"],
                                  ["run", "thrust", "--fmu", "a.fmu", "--fmi", "3", "--interface", "me"],
                                  ["--fmu", "b.fmu", "run", "thrust", "--fmu", "a.fmu", "--fmi", "3",
                                   "--interface", "me"]])
def test_global_options_before_or_after_the_command(argv):
    args = build_parser().parse_args(argv)
    assert (args.fmu, args.fmi, args.interface, args.debug) == ("a.fmu", 3, "me", False)


def test_an_option_before_the_command_is_kept_when_not_repeated_after():
    args = build_parser().parse_args(["--fmi", "3", "identify", "t.csv", "--mode", "uniaxial", "--gauge-length", "80",
                                      "--area", "22", "--out", "f.json"])
    assert args.fmi == 3 and args.fmu is None and args.interface == "cs"


def test_usage_errors_exit_2_in_one_line():
    r = deasim("run", "no-such-scenario")
    assert r.returncode == 2 and r.stderr.strip().count("\n") == 0 and "unknown scenario" in r.stderr
    r = deasim("run", "thrust", "--fmu", "/no/such.fmu")
    assert r.returncode == 2 and "does not exist" in r.stderr and "Traceback" not in r.stderr
    r = deasim("run", "--no-such-option")
    assert r.returncode == 2  # argparse's own


def test_a_failure_exits_1_and_its_traceback_needs_debug(tmp_path):
    bad = tmp_path / "film.json"
    bad.write_text('{"values": {"ogden.mu1": -1.0e5}}')  # mu1 * alpha1 < 0: the FMU refuses it
    r = deasim("run", "step-response", "--params", str(bad), "--out", str(tmp_path / "o"), "--quiet")
    assert r.returncode == 1 and "Traceback" not in r.stderr and "ogden.mu1" in r.stderr, r.stderr
    r = deasim("run", "step-response", "--params", str(bad), "--out", str(tmp_path / "o"), "--quiet", "--debug")
    assert r.returncode != 0 and "Traceback" in r.stderr
