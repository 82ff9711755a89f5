"""`deasim paper --out DIR`: every experiment of the seed in one command.

Runs the cyclic test (Fig. 13), the ramp-hold tests (Figs. 14-15), the work
cycles (Figs. 16-17), the actuator with its frame (Fig. 18) and a voltage
step (the electrical subsystem); writes one PNG per seed figure (fig13.png
... fig18.png, electrical.png), a CSV of every run, claims.json and
index.html: one self-contained page (the figures embedded) with, for each
figure, the seed's caption and claims, our figure, the model's numbers and a
verdict."""

from __future__ import annotations

import base64
import html
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from deasim.runtime.actuator import Actuator
from deasim.experiments.claims import Claim, ClaimSet, evaluate
from deasim.experiments.scenarios import MM, SCENARIOS, ScenarioOutput


@dataclass(frozen=True)
class PaperFigure:
    file: str
    number: str
    caption: str  # the seed's caption
    scenario: str
    draw: str  # a *_figure function of deasim.experiments.figures
    claims: tuple[str, ...]  # keys of the claims shown with it


FIGURES = (
    PaperFigure("fig13.png", "Fig. 13", "Experimental FL curve of a rectangular EDF specimen subjected to mechanical "
                "and electrical loading-unloading cycles (preconditioning).", "cyclic", "cyclic_figure",
                ("C5", "C5h", "C5s")),
    PaperFigure("fig14.png", "Fig. 14", "Trajectory of displacement used to first determine (ramp-hold test) and then "
                "validate the EDF model constants.", "ramp-hold", "ramp_hold_motion_figure", ("P14",)),
    PaperFigure("fig15.png", "Fig. 15", "Time-histories of EDF forces F_ve and F_m. (a) EDF force F_ve response as a "
                "function of time when subjected to the displacement histories as shown in Figure 14 and (b) Maxwell "
                "force F_m response as a function of time when subjected to the displacement histories as shown in "
                "Figure 14.", "ramp-hold", "ramp_hold_force_figure", ("RH", "MX")),
    PaperFigure("fig16.png", "Fig. 16", "Qualitative time plots of voltage command V_B and moving platform position "
                "x = r_s, velocity and acceleration.", "work-cycle", "work_cycle_inputs_figure", ("P16",)),
    PaperFigure("fig17.png", "Fig. 17", "EDF force F_f as function of actuator length and maximum value of imposed "
                "velocity.", "work-cycle", "work_cycle_force_figure", ("C1", "C2", "EB")),
    PaperFigure("fig18.png", "Fig. 18", "EDF force F_f and overall actuator force F_a.", "thrust", "thrust_figure",
                ("C3", "C4")),
    PaperFigure("electrical.png", "Electrical subsystem", "Not a figure of the seed: the RC circuit of its Figure 6(a) "
                "and eq. (4), charge and current after a voltage step at fixed length.", "step-response",
                "step_voltage_figure", ("EL",)),
)


def protocol_claims(outputs: dict[str, ScenarioOutput], claims: ClaimSet) -> None:
    """Figs. 14 and 16 show inputs: the claim is that our runs follow the seed's protocol."""
    rh = outputs["ramp-hold"]
    r = rh.runs["1mm/s_0V"]
    x = r["x"] / MM
    t_peak = 22.0  # 14 -> 36 mm at 1 mm/s
    held = (r["time"] >= t_peak) & (r["time"] <= t_peak + 30.0)
    ok14 = (abs(x[0] - 14) < 1e-9 and abs(np.max(x) - 36) < 1e-9 and np.ptp(x[held]) < 1e-9
            and abs(x[-1] - 29) < 1e-9)
    claims.add("P14", "Fig. 14", "stroke of 22 mm (14 -> 36 mm) at 0.1, 0.5, 1, 5 and 10 mm/s, held 30 s, reduced to "
               "15 mm at 1 mm/s, held another 30 s", "the runs' x follows that protocol",
               [f"rates {', '.join(f'{s:g}' for s in rh.summary['speeds_mm_s'])} mm/s",
                f"1 mm/s run: {x[0]:.0f} -> {np.max(x):.0f} mm, held, -> {x[-1]:.0f} mm"], bool(ok14))
    wc = outputs["work-cycle"]
    r = wc.runs["0.8mm/s"]
    t_open = r.meta["t_open"]
    V, v, a = r["V_B"], r["v"], r["a"]
    opening = r["time"] < t_open - 1e-9
    ok16 = (np.all(V[opening & (r["time"] > 0)] == wc.summary["voltage_V"]) and np.all(V[r["time"] > t_open + 1e-9] == 0)
            and abs(np.max(v) - 0.8e-3) < 1e-12 and abs(r["x"][np.argmin(np.abs(r["time"] - t_open))] - 36 * MM) < 1e-12)
    claims.add("P16", "Fig. 16", "voltage stepped on at the shortest length, opening with a trapezoidal velocity, "
               "voltage removed at the longest length, closing", "the run's inputs follow that protocol",
               [f"V_B {wc.summary['voltage_V'] / 1000:g} kV during the opening, 0 V closing",
                f"peak speed {1e3 * np.max(v):.2f} mm/s reached in {1e3 * np.max(v) / (1e3 * np.max(a)):.2f} s"],
               bool(ok16))


def run_all(act: Actuator, progress: bool = False, log: Callable[[str], None] = print) -> dict[str, ScenarioOutput]:
    outputs = {}
    for name in ("cyclic", "ramp-hold", "work-cycle", "thrust", "step-response"):
        t0 = time.perf_counter()
        outputs[name] = SCENARIOS[name](act, progress=progress)
        log(f"  {name}: {SCENARIOS[name].title} ({time.perf_counter() - t0:.1f} s)")
    return outputs


def all_claims(act: Actuator, outputs: dict[str, ScenarioOutput]) -> ClaimSet:
    claims = evaluate(outputs, float(act.parameter_value("film.E_breakdown")))
    protocol_claims(outputs, claims)
    return claims


def write_paper(out: str | Path, act: Actuator, progress: bool = False,
                log: Callable[[str], None] = print) -> tuple[Path, ClaimSet]:
    from deasim.experiments import figures

    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    log(f"running the seed's experiments with {act.fmu_path.name}:")
    outputs = run_all(act, progress, log)
    claims = all_claims(act, outputs)
    for name, o in outputs.items():
        o.write_csv(folder / f"{name}.csv")
        (folder / f"{name}_summary.json").write_text(json.dumps(o.summary, indent=2) + "\n")
    pngs = {}
    for f in FIGURES:
        fig = getattr(figures, f.draw)(outputs[f.scenario])
        pngs[f.file] = figures.save(fig, folder / f.file)
    (folder / "claims.json").write_text(json.dumps([c.__dict__ | {"verdict": c.verdict} for c in claims.claims],
                                                   indent=2) + "\n")
    page = folder / "index.html"
    page.write_text(render(claims, pngs, act))
    return page, claims


def render(claims: ClaimSet, pngs: dict[str, Path], act: Actuator) -> str:
    by_key = {c.key: c for c in claims.claims}
    e = html.escape
    held = sum(c.holds for c in claims.claims)
    parts = [
        "<!DOCTYPE html>",
        "<html lang='en'><head><meta charset='utf-8'>",
        "<title>The seed's experiments, reproduced by the ConstantForceDEA model</title>",
        "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;line-height:1.4}"
        "figure{margin:0}img{max-width:100%;border:1px solid #ccc}blockquote{color:#444;border-left:4px solid #ccc;"
        "margin:0.5em 0;padding-left:1em}table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #ccc;"
        "padding:4px 8px;text-align:left;vertical-align:top}.holds{color:#075;font-weight:bold}"
        ".fails{color:#b00;font-weight:bold}section{margin-bottom:3em}</style>",
        "</head><body>",
        "<h1>Dynamic modeling of a constant-force dielectric elastomer actuator: the seed's experiments</h1>",
        f"<p>Every experiment of the seed paper run through <code>{e(act.fmu_path.name)}</code> with the default "
        f"parameters (<code>parameters.json</code>; the paper's tables are lost, the film constants are a documented "
        f"substitute calibrated to its claims). <b>{held} of {len(claims.claims)} claims hold.</b> Each figure below "
        "shows the seed's caption, what the seed claims, our figure, the model's numbers and a verdict.</p>",
        "<table><tr><th>claim</th><th>figure</th><th>verdict</th></tr>",
    ]
    for c in claims.claims:
        parts.append(f"<tr><td>{e(c.key)}</td><td>{e(c.figure)}</td>"
                     f"<td class='{'holds' if c.holds else 'fails'}'>{c.verdict}</td></tr>")
    parts.append("</table>")
    for f in FIGURES:
        data = base64.b64encode(pngs[f.file].read_bytes()).decode()
        parts += [f"<section id='{e(f.file.split('.')[0])}'><h2>{e(f.number)}</h2>",
                  f"<blockquote>{e(f.caption)}</blockquote>",
                  f"<figure><img src='data:image/png;base64,{data}' alt='{e(f.number)}: our figure'"
                  f" data-file='{e(f.file)}'></figure>"]
        for key in f.claims:
            c: Claim | None = by_key.get(key)
            if c is None:
                continue
            cls = "holds" if c.holds else "fails"
            parts += ["<table class='claim'>",
                      f"<tr><th>seed</th><td>{e(c.seed)}</td></tr>",
                      f"<tr><th>criterion</th><td>{e(c.criterion)}</td></tr>",
                      f"<tr><th>the model</th><td>{'<br>'.join(e(n) for n in c.numbers)}</td></tr>",
                      f"<tr><th>verdict</th><td class='verdict {cls}' data-claim='{e(c.key)}' "
                      f"data-verdict='{c.verdict}'>{c.verdict}{(' - ' + e(c.note)) if c.note else ''}</td></tr>",
                      "</table>"]
        parts.append("</section>")
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def summary_lines(claims: ClaimSet) -> list[str]:
    return [claims.table(), f"{sum(c.holds for c in claims.claims)} of {len(claims.claims)} claims hold"]


__all__ = ["write_paper", "run_all", "all_claims", "FIGURES"]
