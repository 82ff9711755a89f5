"""Figures of the scenarios (matplotlib, headless).

Each `*_figure` function draws one figure of the seed from a scenario's
output and returns it; the `*_figures` functions are what a Scenario writes
(deasim run), and deasim.experiments.paper saves the same figures under the seed's
figure numbers."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from deasim.experiments.scenarios import MM, ScenarioOutput, phase  # noqa: E402

Figure = Any  # matplotlib.figure.Figure


def save(fig: Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# -- Fig. 13: cyclic test -------------------------------------------------------------

VOLTAGE_COLOURS = {0.0: "C0", 3000.0: "C1", 6000.0: "C3"}


def cyclic_figure(out: ScenarioOutput) -> Figure:
    r = out.runs["cyclic"]
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.5), gridspec_kw={"width_ratios": [3, 2]})
    ax = axs[0]
    cycles = r.meta["cycles"]
    seen: set[float] = set()
    last = {V: max(k for k, c in enumerate(cycles) if c[2] == V) for V in {c[2] for c in cycles}}
    for k, (t0, t1, V) in enumerate(cycles):
        sel = (r["time"] >= t0 - 1e-9) & (r["time"] <= t1 + 1e-9)
        label = f"{V / 1000:g} kV" if V not in seen else None
        seen.add(V)
        ax.plot(r["x"][sel] / MM, r["F_f"][sel], color=VOLTAGE_COLOURS.get(V, "k"), lw=1.6 if k == last[V] else 0.6,
                alpha=1.0 if k == last[V] else 0.5, label=label)
    first = r["time"] <= cycles[0][0] + 1e-9
    ax.plot(r["x"][first] / MM, r["F_f"][first], ":", color="0.4", label="first stretch from 5 mm")
    ax.set(xlabel="actuator length x (mm)", ylabel="film force F_f (N)",
           title="Cyclic test at 1 mm/s: force-length loops (seed Fig. 13)")
    ax.legend(title="voltage (last cycle bold)")
    ax.grid(alpha=0.3)
    ax = axs[1]
    per = out.summary["last_cycle"]
    volts = [float(v) for v in per]
    ax.bar([f"{v / 1000:g} kV" for v in volts], [per[f"{v:g}"]["loop_area_mJ"] for v in volts],
           color=[VOLTAGE_COLOURS.get(v, "k") for v in volts])
    ax.set(ylabel="hysteresis: loop area (mJ per cycle)",
           title=f"Hysteresis per voltage (spread {out.summary['loop_area_spread_percent']:.2g} %)")
    ax.grid(alpha=0.3, axis="y")
    return fig


def cyclic_figures(out: ScenarioOutput, folder: Path) -> list[Path]:
    return [save(cyclic_figure(out), folder / "cyclic_F_f_loops.png")]


# -- Figs. 14-15: ramp-hold tests ------------------------------------------------------


def ramp_hold_motion_figure(out: ScenarioOutput) -> Figure:
    fig, ax = plt.subplots(figsize=(8, 4))
    for s in out.summary["speeds_mm_s"]:
        r = out.runs[f"{s:g}mm/s_0V"]
        ax.plot(r["time"], r["x"] / MM, label=f"{s:g} mm/s")
    ax.set(xlabel="time t (s)", ylabel="length x (mm)", title="Ramp-hold displacement histories (seed Fig. 14)")
    ax.legend(title="ramp speed")
    ax.grid(alpha=0.3)
    return fig


def ramp_hold_force_figure(out: ScenarioOutput) -> Figure:
    v = out.summary["voltage_V"]
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.5))
    for s in out.summary["speeds_mm_s"]:
        r0, r1 = out.runs[f"{s:g}mm/s_0V"], out.runs[f"{s:g}mm/s_{v:g}V"]
        axs[0].plot(r0["time"], r0["F_ve"], label=f"{s:g} mm/s")
        axs[1].plot(r0["time"], r1["F_f"] - r0["F_f"], label=f"{s:g} mm/s")
    axs[0].set(xlabel="time t (s)", ylabel="film force F_ve (N)", title="(a) F_ve at 0 kV")
    axs[1].set(xlabel="time t (s)", ylabel=f"F_f({v / 1000:g} kV) - F_f(0 kV) (N)",
               title=f"(b) Maxwell force by subtraction, {v / 1000:g} kV")
    for a in axs:
        a.legend(title="ramp speed", fontsize=8)
        a.grid(alpha=0.3)
    fig.suptitle("Ramp-hold tests (seed Fig. 15)")
    return fig


def ramp_hold_figures(out: ScenarioOutput, folder: Path) -> list[Path]:
    return [save(ramp_hold_motion_figure(out), folder / "ramp-hold_x.png"),
            save(ramp_hold_force_figure(out), folder / "ramp-hold_F_ve_and_maxwell.png")]


# -- Figs. 16-17: work cycles ----------------------------------------------------------


def work_cycle_inputs_figure(out: ScenarioOutput, label: str | None = None) -> Figure:
    label = label or next(iter(out.runs))
    r = out.runs[label]
    fig, axs = plt.subplots(4, 1, figsize=(8, 8), sharex=True)
    for ax, (name, scale, unit) in zip(axs, (("V_B", 1e-3, "kV"), ("x", 1e3, "mm"), ("v", 1e3, "mm/s"),
                                             ("a", 1e3, "mm/s2"))):
        ax.plot(r["time"], r[name] * scale, drawstyle="steps-post" if name in ("V_B", "a") else "default")
        ax.set(ylabel=f"{name} ({unit})")
        ax.grid(alpha=0.3)
    axs[-1].set(xlabel="time t (s)")
    axs[0].set_title(f"Work cycle inputs, {label} peak speed (seed Fig. 16)")
    return fig


def work_cycle_force_figure(out: ScenarioOutput) -> Figure:
    fig, axs = plt.subplots(1, 2, figsize=(13, 5), gridspec_kw={"width_ratios": [3, 2]})
    ax = axs[0]
    for k, (label, r) in enumerate(out.runs.items()):
        t_open = r.meta["t_open"]
        op, cl = phase(r, 0.0, t_open), phase(r, t_open, r["time"][-1])
        ax.plot(r["x"][op] / MM, r["F_f"][op], color=f"C{k}", label=f"{label} opening, ON")
        ax.plot(r["x"][cl] / MM, r["F_f"][cl], "--", color=f"C{k}", label=f"{label} closing, OFF")
    lo, hi = out.summary["x_range_mm"]
    ax.axvspan(lo, hi, color="0.93", zorder=0)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set(xlabel="actuator length x (mm)", ylabel="film force F_f (N)",
           title=f"Film force, {out.summary['voltage_V'] / 1000:g} kV opening (seed Fig. 17)")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    ax = axs[1]
    s = [float(k) for k in out.summary["runs"]]
    ax.plot(s, [v["delta_F_f_mean_N"] for v in out.summary["runs"].values()], "o-", label=f"mean over {lo:g}-{hi:g} mm")
    ax.plot(s, [v["delta_F_f_at_25mm_N"] for v in out.summary["runs"].values()], "s--", label="at x = 25 mm")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set(xscale="log", xlabel="peak speed (mm/s)", ylabel="actuation force Delta F_f (N)",
           title="Actuation force against speed")
    ax.legend()
    ax.grid(alpha=0.3, which="both")
    return fig


def work_cycle_figures(out: ScenarioOutput, folder: Path) -> list[Path]:
    return [save(work_cycle_inputs_figure(out), folder / "work-cycle_inputs.png"),
            save(work_cycle_force_figure(out), folder / "work-cycle_F_f.png")]


# -- Fig. 18: the actuator with its frame -------------------------------------------------


def thrust_figure(out: ScenarioOutput) -> Figure:
    r = out.runs["thrust"]
    t_open = r.meta["t_open"]
    op, cl = phase(r, 0.0, t_open), phase(r, t_open, r["time"][-1])
    fig, ax = plt.subplots(figsize=(8, 5))
    ax.plot(r["x"][op] / MM, r["F_f"][op], color="C0", label="F_f opening, ON")
    ax.plot(r["x"][cl] / MM, r["F_f"][cl], "--", color="C0", label="F_f closing, OFF")
    ax.plot(r["x"][op] / MM, r["F_a"][op], color="C3", label="F_a opening, ON")
    ax.plot(r["x"][cl] / MM, r["F_a"][cl], "--", color="C3", label="F_a closing, OFF")
    ax.plot(r["x"][op] / MM, -r["F_s"][op], ":", color="C2", label="-F_s (frame)")
    lo, hi = out.summary["x_range_mm"]
    ax.axvspan(lo, hi, color="0.9", zorder=0, label=f"{lo:g}-{hi:g} mm")
    ax.axhline(0.0, color="k", lw=0.6)
    s = out.summary
    ax.set(xlabel="actuator length x (mm)", ylabel="force (N)",
           title=f"Film force and available thrust (seed Fig. 18), {s['voltage_V'] / 1000:g} kV, {s['v_max_mm_s']:g} mm/s\n"
                 f"ON thrust over {lo:g}-{hi:g} mm: {s['on_thrust_mean_N']:+.3f} N, band {s['on_thrust_band_N']:.3f} N")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return fig


def thrust_figures(out: ScenarioOutput, folder: Path) -> list[Path]:
    return [save(thrust_figure(out), folder / "thrust_F_f_F_a.png")]


# -- the electrical subsystem --------------------------------------------------------------


def step_voltage_figure(out: ScenarioOutput) -> Figure:
    rv = out.runs["voltage-step"]
    fig, axs = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    axs[0].plot(rv["time"] * 1e3, rv["i_B"] * 1e3)
    axs[0].set(ylabel="source current i_B (mA)")
    axs[1].plot(rv["time"] * 1e3, rv["q"] * 1e6)
    axs[1].set(ylabel="charge q (uC)")
    axs[2].plot(rv["time"] * 1e3, rv["F_em"])
    axs[2].set(ylabel="Maxwell force F_em (N)", xlabel="time t (ms)")
    s = out.summary
    axs[0].set_title(f"Voltage step on and off at fixed length: tau = {1e3 * s['charge_time_constant_measured_s']:.4g} ms "
                     f"(R_E C_DE k = {1e3 * s['charge_time_constant_model_s']:.4g} ms)")
    for a in axs:
        a.grid(alpha=0.3)
    return fig


def step_position_figure(out: ScenarioOutput) -> Figure:
    rp = out.runs["position-step"]
    fig, axs = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    axs[0].plot(rp["time"], rp["F_ve"], label="F_ve")
    axs[0].plot(rp["time"], rp["F_f"], label="F_f")
    axs[0].set(ylabel="force (N)", title="Position jump with the voltage on")
    axs[0].legend()
    axs[1].plot(rp["time"], rp["x"] / MM)
    axs[1].set(ylabel="length x (mm)", xlabel="time t (s)")
    for a in axs:
        a.grid(alpha=0.3)
    return fig


def step_response_figures(out: ScenarioOutput, folder: Path) -> list[Path]:
    return [save(step_voltage_figure(out), folder / "step-response_voltage.png"),
            save(step_position_figure(out), folder / "step-response_position.png")]


def write_figures(out: ScenarioOutput, folder: Path) -> list[Path]:
    """The figures of a scenario's output, by the scenario that made it."""
    from deasim.experiments.scenarios import SCENARIOS

    return SCENARIOS[out.name].figures(out, folder)


# -- frame design ------------------------------------------------------------------------


def design_figures(design: Any, film_params: Any, speeds: Any, folder: Path) -> list[Path]:
    """F_f, F_s and F_a against x in both states (seed Figs. 4 and 18), and the
    thrust band against the peak speed."""
    folder.mkdir(parents=True, exist_ok=True)
    r = design.verification
    t_open = r.meta["t_open"]
    op, cl = phase(r, 0.0, t_open), phase(r, t_open, r["time"][-1])
    fig, ax = plt.subplots(figsize=(8, 5))
    for sel, style, label in ((op, "-", "ON, opening"), (cl, "--", "OFF, closing")):
        ax.plot(r["x"][sel] / MM, r["F_f"][sel], style, color="C0", label=f"F_f {label}")
        ax.plot(r["x"][sel] / MM, r["F_s"][sel], style, color="C2", label=f"F_s {label}")
        ax.plot(r["x"][sel] / MM, r["F_a"][sel], style, color="C3", label=f"F_a {label}")
    lo, hi = design.settings["x_range_mm"]
    ax.axvspan(lo, hi, color="0.9", zorder=0, label=f"design range {lo:g}-{hi:g} mm")
    ax.set(xlabel="actuator length x (mm)", ylabel="force (N)",
           title=f"Designed frame: F_a band {design.band_N:.3f} N about {design.mean_N:.3f} N ({design.settings['state'].upper()})")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    p1 = save(fig, folder / "design_forces.png")
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot([s for s, _, _ in speeds], [b for _, b, _ in speeds], "o-")
    ax.axvline(design.settings["v_max_mm_s"], color="0.6", ls=":", label="design speed")
    ax.set(xscale="log", xlabel="peak speed (mm/s)", ylabel="thrust band max - min (N)",
           title="Thrust band of the designed frame against speed")
    ax.legend()
    ax.grid(alpha=0.3, which="both")
    return [p1, save(fig, folder / "design_band_vs_speed.png")]


__all__ = ["write_figures", "save"]
