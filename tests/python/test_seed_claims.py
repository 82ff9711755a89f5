"""The seed's claims hold with the default parameters: 6 kV work cycles with a
film that keeps its tension and an actuation force that fades with speed
(Figs. 16-17), a thrust flat about 0 N with the default frame (Fig. 18), a
run without warnings, the cyclic test (Fig. 13); and `deasim paper`
reproduces every figure in a page a browser renders.

Each test computes its claim from the runs with its own arithmetic, checks
it, and prints the numbers and the figures it wrote."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from deasim import Actuator
from deasim.experiments.claims import evaluate
from deasim.experiments.scenarios import MM, SCENARIOS, ScenarioOutput
from fmi_driver import OK, RawFMU

SPEEDS = (0.4, 0.8, 2.0, 5.0, 10.0)
RANGE = (19 * MM, 33 * MM)


@pytest.fixture(scope="module")
def act(fmu_path):
    with Actuator(fmu_path) as a:
        yield a


@pytest.fixture(scope="module")
def work_cycles(act, tmp_path_factory) -> tuple[ScenarioOutput, list[Path]]:
    out = SCENARIOS["work-cycle"](act)
    figs = SCENARIOS["work-cycle"].figures(out, tmp_path_factory.mktemp("work-cycle"))
    return out, figs


def opening_closing(r) -> tuple[np.ndarray, np.ndarray]:
    t_open = r.meta["t_open"]
    return r["time"] <= t_open + 1e-12, r["time"] > t_open + 1e-12


def test_c1_the_film_keeps_tension_in_every_6kV_work_cycle(work_cycles):
    out, figs = work_cycles
    assert out.summary["voltage_V"] == 6000.0
    for s in SPEEDS:
        r = out.runs[f"{s:g}mm/s"]
        op, cl = opening_closing(r)
        lowest_open, lowest_close = float(np.min(r["F_f"][op])), float(np.min(r["F_f"][cl & in_range(r["x"])]))
        print(f"{s:g} mm/s: smallest F_f opening {lowest_open:.3f} N, closing over 19-33 mm {lowest_close:.3f} N")
        assert lowest_open > 0 and lowest_close > 0
        assert np.max(r["V_B"][op & (r["time"] > 0)]) == np.min(r["V_B"][op & (r["time"] > 0)]) == 6000.0
        assert np.all(r["V_B"][cl] == 0.0)
    print("figures:", *figs)


def test_c2_the_actuation_force_falls_with_speed_and_vanishes(work_cycles):
    out, figs = work_cycles
    xs = np.linspace(*RANGE, 57)  # every 0.25 mm, as the scenario's summary
    mean = []
    for s in SPEEDS:
        r = out.runs[f"{s:g}mm/s"]
        op, cl = opening_closing(r)
        o, c = np.argsort(r["x"][op]), np.argsort(r["x"][cl])
        on = np.interp(xs, r["x"][op][o], r["F_f"][op][o])
        off = np.interp(xs, r["x"][cl][c], r["F_f"][cl][c])
        mean.append(float(np.mean(off - on)))
    print("mean Delta F_f over 19-33 mm: " + ", ".join(f"{s:g} mm/s {d:+.3f} N" for s, d in zip(SPEEDS, mean)))
    assert mean[0] > 0 and mean[1] > 0
    assert all(a > b for a, b in zip(mean, mean[1:]))
    assert mean[-1] <= 0.25 * mean[0]
    # the scenario's own summary says the same
    np.testing.assert_allclose([out.summary["runs"][f"{s:g}"]["delta_F_f_mean_N"] for s in SPEEDS], mean, atol=1e-9)
    print("figures:", *figs)


def in_range(x: np.ndarray) -> np.ndarray:
    return (x >= RANGE[0] - 1e-12) & (x <= RANGE[1] + 1e-12)  # the range's ends included, to rounding


def thrust_numbers(r, film) -> dict[str, float]:
    op, _ = opening_closing(r)
    sel = op & in_range(r["x"])
    fop, _ = opening_closing(film)
    fsel = fop & in_range(film["x"])
    f_ref = float(np.mean(film["F_f"][fsel]))
    return {"mean": float(np.mean(r["F_a"][sel])), "band": float(np.ptp(r["F_a"][sel])), "F_ref": f_ref}


def test_c3_the_default_frame_gives_a_flat_thrust_about_zero(act, tmp_path):
    out = SCENARIOS["thrust"](act)
    n = thrust_numbers(out.runs["thrust"], out.runs["film-alone"])
    figs = SCENARIOS["thrust"].figures(out, tmp_path)
    print(f"ON thrust over 19-33 mm: mean {n['mean']:+.4f} N ({100 * n['mean'] / n['F_ref']:+.2f} % of F_ref), band "
          f"{n['band']:.4f} N ({100 * n['band'] / n['F_ref']:.2f} %), F_ref {n['F_ref']:.3f} N; figures:", *figs)
    assert abs(n["mean"]) <= 0.10 * n["F_ref"] and n["band"] <= 0.16 * n["F_ref"]
    assert out.summary["F_ref_N"] == pytest.approx(n["F_ref"], rel=1e-12)


def test_c3_deasim_design_finds_such_a_frame_from_scratch(fmu_path, tmp_path):
    """`deasim design --voltage 6000 --target 0` (ON state, 0.8 mm/s, links
    <= 60 mm) finds a frame that meets the claim, says so in its exit status,
    and builds a joint that needs no spring as a plain pivot."""
    out = tmp_path / "FRAME.json"
    r = subprocess.run([sys.executable, "-m", "deasim", "--fmu", str(fmu_path), "design", "--voltage", "6000",
                        "--target", "0", "--out", str(out)], capture_output=True, text=True, timeout=900)
    print(r.stdout)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "FAILS" not in r.stdout and "design succeeded" in r.stdout
    doc = json.loads(out.read_text())
    with Actuator(fmu_path, params=doc["values"]) as a:
        th = SCENARIOS["thrust"](a)
    n = thrust_numbers(th.runs["thrust"], th.runs["film-alone"])
    print(f"designed frame: mean {n['mean']:+.4f} N, band {n['band']:.4f} N, F_ref {n['F_ref']:.3f} N")
    assert abs(n["mean"]) <= 0.10 * n["F_ref"] and n["band"] <= 0.16 * n["F_ref"]
    for h in doc["hinges"].values():
        assert h["ok"], h
        assert h["K"] == 0.0 or h["K"] > 1e-3 * max(g["K"] for g in doc["hinges"].values())


def test_c4_the_default_work_cycle_runs_without_a_warning(fmu_path):
    """Through the raw FMI calls: initialisation at 6 kV and 14 mm returns
    fmi2OK, and no step of the 0.8 mm/s cycle with the default frame warns."""
    from deasim.experiments.scenarios import work_cycle_profiles

    motion, volts, _ = work_cycle_profiles(0.8 * MM, 6000.0)
    f = RawFMU(fmu_path, logging_on=False)
    try:
        assert f.init(inputs={"x": 0.014, "V_B": 6000.0}) == OK
        t, dt = 0.0, 0.01
        while t < motion.end_time - 1e-9:
            x, v, a = motion.state(t)
            f.set_real({"x": x, "v": v, "a": a, "V_B": volts.value(t)})
            assert f.step(t, dt) == OK, f.messages()
            t += dt
        assert f.log == [], f.log
    finally:
        f.free()


def test_c4_the_demo_runs_without_a_warning_and_prints_the_claims(fmu_path, tmp_path):
    r = subprocess.run([sys.executable, "-m", "deasim", "--fmu", str(fmu_path), "demo", "--out", str(tmp_path), "--quiet"],
                       capture_output=True, text=True, timeout=600)
    print(r.stdout[-3000:])
    assert r.returncode == 0, r.stderr
    assert "FMU warning" not in r.stdout and "warning" not in r.stderr.lower()
    for key in ("C1", "C2", "C3", "C4", "C5"):
        assert any(line.startswith(key + " ") and " holds " in line for line in r.stdout.splitlines()), key


def test_c5_the_cyclic_test_keeps_tension_and_its_hysteresis_ignores_the_voltage(act, tmp_path):
    out = SCENARIOS["cyclic"](act)
    r = out.runs["cyclic"]
    cycles = r.meta["cycles"]
    assert [c[2] for c in cycles] == [0.0] * 8 + [3000.0] * 3 + [6000.0] * 3
    assert np.min(r["x"][r["time"] > cycles[0][0]]) == pytest.approx(0.014) and np.max(r["x"]) == pytest.approx(0.036)
    lowest = float(np.min(r["F_f"]))
    areas = {}
    for V in (0.0, 3000.0, 6000.0):
        t0, t1, _ = [c for c in cycles if c[2] == V][-1]
        sel = (r["time"] >= t0) & (r["time"] <= t1)
        areas[V] = float(np.sum(0.5 * (r["F_f"][sel][1:] + r["F_f"][sel][:-1]) * np.diff(r["x"][sel])))
    figs = SCENARIOS["cyclic"].figures(out, tmp_path)
    print(f"smallest F_f {lowest:.3f} N; loop areas " + ", ".join(f"{V / 1000:g} kV {1e3 * a:.3f} mJ"
                                                              for V, a in areas.items()), "; figures:", *figs)
    assert lowest > 0
    assert all(a > 0 for a in areas.values())
    assert (max(areas.values()) - min(areas.values())) <= 0.10 * np.mean(list(areas.values()))
    assert figs and all(p.stat().st_size > 10_000 for p in figs)


def test_claims_module_agrees_with_the_tests(act):
    """The verdicts the demo and the paper print come from the same criteria."""
    outs = {n: SCENARIOS[n](act) for n in ("work-cycle", "thrust", "cyclic")}
    claims = {c.key: c for c in evaluate(outs, 3e8).claims}
    for key in ("C1", "C2", "C3", "C4", "C5", "C5h", "EB"):
        assert claims[key].holds, claims[key]
    assert not claims["C5s"].holds and claims["C5s"].note  # stress softening is outside the model, said so


# -- deasim paper ------------------------------------------------------------------------

CHECKER = """<script>
window.addEventListener("load", function () {
  var imgs = Array.prototype.slice.call(document.images);
  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; });
  document.body.setAttribute("data-images", ok.length + "/" + imgs.length);
});
</script>"""


def rendered(page: Path, profile: Path) -> str:
    """The page's DOM after Chromium (headless) loaded it and ran the
    image check the test adds to a copy of it."""
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    assert chromium, "Debian's chromium is installed by ./build.sh test"
    probe = page.with_name("_rendered_check.html")
    probe.write_text(page.read_text().replace("</body>", CHECKER + "</body>"))
    r = subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                        "--disable-background-networking", "--disable-component-update", "--disable-sync",
                        f"--user-data-dir={profile}", "--virtual-time-budget=10000", "--dump-dom", probe.as_uri()],
                       capture_output=True, text=True, timeout=60)
    probe.unlink()
    assert r.returncode == 0, r.stderr[-2000:]
    return r.stdout


def test_deasim_paper_reproduces_every_figure_in_a_page_a_browser_renders(fmu_path, tmp_path):
    out = tmp_path / "paper"
    r = subprocess.run([sys.executable, "-m", "deasim", "--fmu", str(fmu_path), "paper", "--out", str(out), "--quiet"],
                       capture_output=True, text=True, timeout=600)
    print(r.stdout[-2500:])
    assert r.returncode == 0, r.stderr
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert pngs == ["electrical.png", "fig13.png", "fig14.png", "fig15.png", "fig16.png", "fig17.png", "fig18.png"]
    assert {p.name for p in out.glob("*.csv")} == {"cyclic.csv", "ramp-hold.csv", "work-cycle.csv", "thrust.csv",
                                                   "step-response.csv"}
    claims = json.loads((out / "claims.json").read_text())
    dom = rendered(out / "index.html", tmp_path / "chromium-profile")
    assert 'data-images="7/7"' in dom, "every figure is rendered (no broken image)"
    for c in claims:
        assert f"data-claim=\"{c['key']}\" data-verdict=\"{c['verdict']}\"" in dom, c["key"]
    assert dom.count('data-verdict="holds"') + dom.count('data-verdict="does not hold"') == len(claims)
    for caption in ("Experimental FL curve", "Trajectory of displacement", "EDF force F_f and overall actuator force"):
        assert caption in dom
    # the check would see a broken figure
    broken = out / "broken.html"
    broken.write_text((out / "index.html").read_text().replace("base64,", "base64,AAAA", 1))
    assert 'data-images="6/7"' in rendered(broken, tmp_path / "chromium-profile")
