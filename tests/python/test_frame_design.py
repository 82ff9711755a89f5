"""Frame design and hinge dimensioning: the designed frame's thrust is flat within its band, the hinges within their stress."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import model_reference as ref
from deasim.runtime.resources import default_fmu_path
from deasim import Actuator
from deasim.tools.frame_design import (bending_stress, coil_length_for, dimension_hinge, helical_hinge_stiffness,
                                 reach, simulate_with_frame, stiffness_basis, thrust_band)
from deasim.experiments.scenarios import MM
from fmi_driver import OK, RawFMU


def test_hinge_stiffness_eq39_against_hand_worked_values():
    # d = 1 mm, D = 6 mm, l = 10 mm, spring steel: r = 0.5 mm, R = 2.5 mm
    # k = 0.95 * 206e9 / 2.3 * (0.5e-3)^5 / (2.5e-3 * 0.01) = 85.0869565e9 * 1.25e-12
    assert helical_hinge_stiffness(206e9, 0.3, 1e-3, 6e-3, 0.01) == pytest.approx(0.1063586957, rel=1e-9)
    assert coil_length_for(0.1063586957, 206e9, 0.3, 1e-3, 6e-3) == pytest.approx(0.01, rel=1e-9)
    # M = 0.1 * 0.5 N.m on d = 1 mm, C = 5: (4*25 - 5 - 1)/(4*5*4) = 1.175
    assert bending_stress(0.1, 0.5, 1e-3, 6e-3) == pytest.approx(1.175 * 32 * 0.05 / (math.pi * 1e-9), rel=1e-12)


def test_hinge_dimensioning_meets_the_stiffness_and_says_why_it_fails():
    h = dimension_hinge("K3", 0.331, math.radians(30))
    assert h.ok and h.wire_d_mm is not None
    assert 2 * h.spring_k == pytest.approx(0.331, rel=1e-9)  # K = 2 k
    assert h.stress_MPa <= 1000 and 3 <= h.coils and h.coil_length_mm <= 30
    bad = dimension_hinge("K1", 2.0, 3.0)
    assert not bad.ok and "exceeds 1000 MPa" in bad.reason
    free = dimension_hinge("K2", 0.0, 2.0)
    assert free.ok and "plain pivot" in free.reason


def test_stiffness_basis_is_the_fmus_frame_force():
    r_c, r_r, r_s0, K = 0.045, 0.058, 0.095, (0.03, 0.004, 0.2)
    f = RawFMU(default_fmu_path())
    try:
        params = {"frame.r_c": r_c, "frame.r_r": r_r, "frame.r_s0": r_s0, "frame.K1": K[0], "frame.K2": K[1],
                  "frame.K3": K[2]}
        assert f.init(params=params, inputs={"x": 0.02}) == OK
        xs = np.linspace(0.015, 0.04, 11)
        fmu = []
        for x in xs:
            f.set_real({"x": float(x)})
            fmu.append(f.get("F_s"))
    finally:
        f.free()
    np.testing.assert_allclose(np.array(K) @ stiffness_basis(r_c, r_r, r_s0, xs), fmu, rtol=1e-12)
    o = {"frame.r_c": r_c, "frame.r_r": r_r, "frame.r_s0": r_s0, "frame.K1": K[0], "frame.K2": K[1], "frame.K3": K[2]}
    np.testing.assert_allclose(fmu, [ref.frame_force_virtual_work(float(x), o) for x in xs], rtol=1e-6)


def test_reach_of_a_crank_longer_than_the_rod_stops_where_the_rod_stands_upright():
    lo, hi = reach(0.05, 0.03)
    assert lo == pytest.approx(0.04) and hi == pytest.approx(0.08)


@pytest.fixture(scope="module")
def designed(tmp_path_factory, fmu_path):
    out = tmp_path_factory.mktemp("design") / "FRAME.json"
    # 20 generations of the global search (the default is 60): the design
    # these tests check reaches a band of 0.05 N, the bound below is 0.32 N
    r = subprocess.run([sys.executable, "-m", "deasim", "--fmu", str(fmu_path), "design", "--maxiter", "20", "--out",
                        str(out)], capture_output=True, text=True, timeout=600)
    assert r.returncode in (0, 3), r.stderr
    return out, r


def test_design_at_the_defaults_reaches_the_band(designed):
    out, run = designed
    doc = json.loads(out.read_text())
    v = doc["values"]
    assert doc["design"]["band_N"] <= 0.32, run.stdout
    assert all(v[k] >= 0 for k in ("frame.K1", "frame.K2", "frame.K3"))
    assert v["frame.r_c"] <= 0.060 + 1e-12 and v["frame.r_r"] <= 0.060 + 1e-12
    lo, hi = reach(v["frame.r_c"], v["frame.r_r"])
    assert lo < 0.014 and 0.036 < hi and lo < v["frame.r_s0"] < hi  # the whole stroke, and the undeflected frame
    assert set(doc["hinges"]) == {"K1 crank-ground", "K2 crank-rod", "K3 rod-slider"}
    for h in doc["hinges"].values():
        assert h["reason"]
        if h["ok"] and h["K"] > 0:
            assert 2 * h["spring_k"] == pytest.approx(h["K"], rel=1e-9)
    assert "band against peak speed" in run.stdout
    assert (out.parent / "design_forces.png").stat().st_size > 10_000
    assert (out.parent / "design_band_vs_speed.png").stat().st_size > 10_000


def test_reported_band_equals_a_fresh_fmu_run_with_the_frame_json(designed, fmu_path):
    out, _ = designed
    doc = json.loads(out.read_text())
    res = simulate_with_frame(doc["values"], {}, doc["design"]["voltage_V"], 0.8 * MM, fmu_path)
    mean, lo, hi = thrust_band(res, "on", (19 * MM, 33 * MM))
    assert hi - lo == doc["design"]["band_N"]
    assert mean == doc["design"]["mean_N"]


def test_frame_json_works_everywhere_in_deasim(designed, tmp_path, fmu_path):
    out, _ = designed
    with Actuator(fmu_path, params=out) as act:
        assert act.parameter_value("frame.K3") == json.loads(out.read_text())["values"]["frame.K3"]
    r = subprocess.run([sys.executable, "-m", "deasim", "--fmu", str(fmu_path), "run", "thrust", "--params", str(out),
                        "--out", str(tmp_path), "--quiet"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    band = json.loads((tmp_path / "thrust_summary.json").read_text())["on_thrust_band_N"]
    assert band == pytest.approx(json.loads(out.read_text())["design"]["band_N"], rel=1e-6)
