"""Figures of the scenarios (matplotlib, headless)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from deasim.scenarios import MM, ScenarioOutput, phase  # noqa: E402


def _save(fig: plt.Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def ramp_hold_figures(out: ScenarioOutput, folder: Path) -> list[Path]:
    v = out.summary["voltage_V"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for s in out.summary["speeds_mm_s"]:
        r = out.runs[f"{s:g}mm/s_0V"]
        ax.plot(r["time"], r["F_ve"], label=f"{s:g} mm/s")
    ax.set(xlabel="time t (s)", ylabel="film force F_ve (N)", title="Ramp-hold test at 0 kV (seed Fig. 15a)")
    ax.legend(title="ramp speed")
    ax.grid(alpha=0.3)
    p1 = _save(fig, folder / "ramp-hold_F_ve_0kV.png")
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for s in out.summary["speeds_mm_s"]:
        r0, r1 = out.runs[f"{s:g}mm/s_0V"], out.runs[f"{s:g}mm/s_{v:g}V"]
        ax.plot(r0["time"], r1["F_f"] - r0["F_f"], label=f"{s:g} mm/s")
    ax.set(xlabel="time t (s)", ylabel="Maxwell force F_f(4 kV) - F_f(0 kV) (N)",
           title=f"Maxwell force as the difference of the 0 V and {v:g} V runs (seed Fig. 15b)")
    ax.legend(title="ramp speed")
    ax.grid(alpha=0.3)
    return [p1, _save(fig, folder / "ramp-hold_maxwell.png")]


def work_cycle_figures(out: ScenarioOutput, folder: Path) -> list[Path]:
    fig, ax = plt.subplots(figsize=(8, 5))
    speeds = []
    for label, r in out.runs.items():
        t_open = r.meta["t_open"]
        op, cl = phase(r, 0.0, t_open), phase(r, t_open, r["time"][-1])
        line, = ax.plot(r["x"][op] / MM, r["F_f"][op], label=f"{label} opening, ON")
        ax.plot(r["x"][cl] / MM, r["F_f"][cl], "--", color=line.get_color(), label=f"{label} closing, OFF")
        speeds.append(label)
    ax.set(xlabel="actuator length x (mm)", ylabel="film force F_f (N)",
           title="Work cycle: film force against length (seed Fig. 17)")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    p1 = _save(fig, folder / "work-cycle_F_f.png")
    fig, ax = plt.subplots(figsize=(6, 4))
    s = [float(k) for k in out.summary["runs"]]
    ax.plot(s, [v["delta_F_f_mean_N"] for v in out.summary["runs"].values()], "o-", label="mean over range")
    ax.plot(s, [v["delta_F_f_at_25mm_N"] for v in out.summary["runs"].values()], "s--", label="at x = 25 mm")
    ax.set(xscale="log", xlabel="peak speed (mm/s)", ylabel="actuation force Delta F_f (N)",
           title="Actuation force against speed")
    ax.legend()
    ax.grid(alpha=0.3, which="both")
    return [p1, _save(fig, folder / "work-cycle_delta_F_f.png")]


def thrust_figures(out: ScenarioOutput, folder: Path) -> list[Path]:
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
    ax.set(xlabel="actuator length x (mm)", ylabel="force (N)",
           title=f"Film force and available thrust (seed Fig. 18), {out.summary['voltage_V']:g} V, "
                 f"{out.summary['v_max_mm_s']:g} mm/s")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return [_save(fig, folder / "thrust_F_f_F_a.png")]


def step_response_figures(out: ScenarioOutput, folder: Path) -> list[Path]:
    rv, rp = out.runs["voltage-step"], out.runs["position-step"]
    fig, axs = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    axs[0].plot(rv["time"] * 1e3, rv["i_B"] * 1e3)
    axs[0].set(ylabel="source current i_B (mA)")
    axs[1].plot(rv["time"] * 1e3, rv["q"] * 1e6)
    axs[1].set(ylabel="charge q (uC)")
    axs[2].plot(rv["time"] * 1e3, rv["F_em"], label="F_em")
    axs[2].set(ylabel="Maxwell force F_em (N)", xlabel="time t (ms)")
    axs[0].set_title("Voltage step on and off at fixed length")
    for a in axs:
        a.grid(alpha=0.3)
    p1 = _save(fig, folder / "step-response_voltage.png")
    fig, axs = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    axs[0].plot(rp["time"], rp["F_ve"], label="F_ve")
    axs[0].plot(rp["time"], rp["F_f"], label="F_f")
    axs[0].set(ylabel="force (N)", title="Position jump with the voltage on")
    axs[0].legend()
    axs[1].plot(rp["time"], rp["x"] / MM)
    axs[1].set(ylabel="length x (mm)", xlabel="time t (s)")
    for a in axs:
        a.grid(alpha=0.3)
    return [p1, _save(fig, folder / "step-response_position.png")]


FIGURES = {
    "ramp-hold": ramp_hold_figures,
    "work-cycle": work_cycle_figures,
    "thrust": thrust_figures,
    "step-response": step_response_figures,
}


def write_figures(out: ScenarioOutput, folder: Path) -> list[Path]:
    folder.mkdir(parents=True, exist_ok=True)
    return FIGURES[out.name](out, folder)


__all__ = ["write_figures"]


def design_figures(design, film_params, speeds, folder: Path) -> list[Path]:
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
    p1 = _save(fig, folder / "design_forces.png")
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot([s for s, _, _ in speeds], [b for _, b, _ in speeds], "o-")
    ax.axvline(design.settings["v_max_mm_s"], color="0.6", ls=":", label="design speed")
    ax.set(xscale="log", xlabel="peak speed (mm/s)", ylabel="thrust band max - min (N)",
           title="Thrust band of the designed frame against speed")
    ax.legend()
    ax.grid(alpha=0.3, which="both")
    return [p1, _save(fig, folder / "design_band_vs_speed.png")]
