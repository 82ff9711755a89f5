"""Figures of the load scenarios (deasim.experiments.load_scenarios, deasim.tools.cosim)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from deasim.experiments.figures import plt, save
from deasim.experiments.scenarios import MM, ScenarioOutput


def free_stroke_figures(out: ScenarioOutput, folder: Path) -> list[Path]:
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.2))
    for label, r in out.runs.items():
        axs[0].plot(r["time"], r["x"] / MM, label=f"{float(label) / 1000:g} kV")
    axs[0].axhline(out.summary["x_rest_mm"], color="0.5", lw=0.6, ls=":")
    axs[0].set(xlabel="time (s)", ylabel="platform position x (mm)",
               title=f"Stroke against a {out.summary['spring_N_per_m']:g} N/m spring, voltage on then off")
    axs[0].legend(fontsize=8)
    volts = np.array([float(k) for k in out.summary["runs"]])
    s = out.summary["runs"]
    axs[1].plot(volts / 1000, [s[k]["stroke_mm"] for k in s], "o-", label="at switch-off (with creep)")
    axs[1].plot(volts / 1000, [s[k]["stroke_after_50ms_mm"] for k in s], "s--", label="50 ms after switch-on")
    axs[1].set(xlabel="V_B (kV)", ylabel="stroke (mm)", title="Stroke-voltage curve")
    axs[1].legend()
    for ax in axs:
        ax.grid(alpha=0.3)
    return [save(fig, folder / "free-stroke.png")]


def lift_figures(out: ScenarioOutput, folder: Path) -> list[Path]:
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.2))
    for label, r in out.runs.items():
        axs[0].plot(r["time"], r["x"] / MM, label=f"{float(label) * 1000:g} g")
    axs[0].set(xlabel="time (s)", ylabel="platform position x (mm)",
               title=f"Lifting a weight: {out.summary['V_hold_V'] / 1000:g} kV switched off at 0.1 s")
    axs[0].invert_yaxis()
    axs[0].legend(fontsize=8, title="mass")
    s = out.summary["runs"]
    m = np.array([float(k) for k in s]) * 1000
    axs[1].plot(m, [s[k]["lift_mm"] for k in s], "o-", label="lift at the end")
    axs[1].plot(m, [s[k]["lift_after_100ms_mm"] for k in s], "s--", label="lift after 100 ms")
    axs[1].set(xlabel="mass (g)", ylabel="lift (mm)", title="Stroke and rise time against the mass")
    ax2 = axs[1].twinx()
    ax2.plot(m, [s[k]["rise_time_10_90_ms"] or np.nan for k in s], "^:", color="C3", label="rise time 10-90 %")
    ax2.set_ylabel("rise time 10-90 % (ms)", color="C3")
    axs[1].legend(loc="upper right")
    for ax in axs:
        ax.grid(alpha=0.3)
    return [save(fig, folder / "lift.png")]


def blocked_force_figures(out: ScenarioOutput, folder: Path) -> list[Path]:
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.2))
    for label, r in out.runs.items():
        axs[0].plot(r["time"], r["F_stop"], label=f"x = {label} mm")
        p = out.summary["positions"][label]
        axs[1].plot(np.array(p["voltages_V"]) / 1000, p["blocked_force_N"], "o-", label=f"x = {label} mm")
    axs[0].set(xlabel="time (s)", ylabel="force on the stops F_stop (N)", title="Clamped platform, voltage steps")
    axs[1].set(xlabel="V_B (kV)", ylabel="blocked force: F_stop - F_stop(0 V) (N)", title="Blocked force against voltage")
    for ax in axs:
        ax.grid(alpha=0.3)
        ax.legend()
    return [save(fig, folder / "blocked-force.png")]


def position_control_figures(out: ScenarioOutput, folder: Path) -> list[Path]:
    r = out.runs["control"]
    fig, axs = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    axs[0].plot(r["time"], r["x_set"] / MM, "k--", lw=1, label="set point")
    axs[0].plot(r["time"], r["x"] / MM, label="x")
    axs[0].set(ylabel="position (mm)", title="PI position control on V_B (limited, slew-rate limited)")
    axs[0].legend()
    axs[1].plot(r["time"], (r["x_set"] - r["x"]) * 1e6)
    axs[1].set(ylabel="tracking error (um)")
    axs[2].plot(r["time"], r["V_B"] / 1000, label="V_B")
    axs[2].set(ylabel="V_B (kV)", xlabel="time (s)")
    ax2 = axs[2].twinx()
    ax2.step(r["time"], r["F_ext"], color="C3", where="post", label="F_ext")
    ax2.set_ylabel("F_ext (N)", color="C3")
    for ax in axs:
        ax.grid(alpha=0.3)
    return [save(fig, folder / "position-control.png")]


def cosim_figures(out: ScenarioOutput, folder: Path) -> list[Path]:
    errors = out.summary["errors"]
    h = np.array([float(k) for k in errors]) * 1e3
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.2))
    for master, style in (("fmpy", "o-"), ("libcosim", "s--")):
        if master in next(iter(errors.values())):
            axs[0].loglog(h, [errors[k][master]["x"] for k in errors], style, label=f"{master}: x / stroke")
            axs[0].loglog(h, [errors[k][master]["F"] for k in errors], style, alpha=0.5,
                          label=f"{master}: F / its range")
    axs[0].set(xlabel="communication step h (ms)", ylabel="worst coupling error",
               title="Co-simulation against the built-in load")
    axs[0].legend(fontsize=8)
    ref = out.runs["built-in"]
    axs[1].plot(ref["time"], ref["x"] / MM, "k", lw=2, label="built-in load")
    for key, style in (("fmpy 0.001", "-"), ("fmpy 0.01", "-"), ("libcosim 0.001", "--"), ("libcosim 0.01", "--")):
        if key in out.runs:
            r = out.runs[key]
            axs[1].plot(r["time"], r["x"] / MM, style, lw=1, label=key.replace("0.001", "1 ms").replace("0.01", "10 ms"))
    axs[1].set(xlabel="time (s)", ylabel="x (mm)", title="Platform position", ylim=(ref["x"].min() / MM - 5,
                                                                                 ref["x"].max() / MM + 5))
    axs[1].legend(fontsize=8)
    for ax in axs:
        ax.grid(alpha=0.3, which="both")
    return [save(fig, folder / "cosim.png")]
