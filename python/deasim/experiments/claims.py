"""The seed's claims, checked on the model's runs.

Each Claim names the seed's figure, says what the seed reports (in its own
words where it has them), the criterion we read it as, the model's numbers
and whether the claim holds.  The demo prints them as a table, `deasim paper`
puts them beside the figures.  The tests check the same criteria on the runs
with their own arithmetic."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

from deasim.experiments.scenarios import ScenarioOutput

SPEEDS = ("0.4", "0.8", "2", "5", "10")


@dataclass
class Claim:
    key: str  # C1 ... or a short name
    figure: str  # "Fig. 13", ...
    seed: str  # what the seed reports
    criterion: str  # how we read it
    numbers: list[str]
    holds: bool
    note: str = ""

    @property
    def verdict(self) -> str:
        return "holds" if self.holds else "does not hold"


@dataclass
class ClaimSet:
    claims: list[Claim] = field(default_factory=list)

    def add(self, *args: Any, **kwargs: Any) -> None:
        self.claims.append(Claim(*args, **kwargs))

    def table(self) -> str:
        rows = [f"{'claim':<6} {'figure':<12} {'verdict':<14} the model's numbers"]
        for c in self.claims:
            rows.append(f"{c.key:<6} {c.figure:<12} {c.verdict:<14} {'; '.join(c.numbers)}")
            rows.append(f"{'':<6} {'':<12} {'':<14} ({c.criterion})")
        return "\n".join(rows)


def cyclic_claims(out: ScenarioOutput, claims: ClaimSet) -> None:
    s = out.summary
    claims.add("C5", "Fig. 13", "the film keeps tension through the cyclic test (8 cycles at 0 V, 3 at 3 kV, "
               "3 at 6 kV, 14 <-> 36 mm at 1 mm/s)", "F_f > 0 throughout",
               [f"smallest F_f {s['min_F_f_N']:.3f} N"], s["min_F_f_N"] > 0.0)
    areas = ", ".join(f"{float(v) / 1000:g} kV: {d['loop_area_mJ']:.3f} mJ" for v, d in s["last_cycle"].items())
    claims.add("C5h", "Fig. 13", "\"Sensible difference between the loading and unloading forces (hysteresis) ... "
               "whose magnitude is rather insensitive to EDF electrical activation\"",
               "loop areas of the last cycle at 0, 3 and 6 kV within 10 % of each other",
               [areas, f"spread {s['loop_area_spread_percent']:.2g} %"], s["loop_area_spread_percent"] <= 10.0)
    claims.add("C5s", "Fig. 13", "\"A reduction in stress (stress softening) at a given strain on each successive "
               "loading\" and a permanent set", "successive 0 V cycles soften",
               ["the quasi-linear viscoelastic model has no damage and no permanent set: its cycles repeat"],
               False, "outside the model (the seed fits a preconditioned, stabilised film)")


def ramp_hold_claims(out: ScenarioOutput, claims: ClaimSet) -> None:
    runs = out.summary["runs"]
    fast = runs.get("10")
    if fast is not None:
        r = fast["relaxation_in_hold_percent"]
        claims.add("RH", "Figs. 14-15", "VHB-like stress relaxation during the 30 s holds of the ramp-hold test",
                   "25-70 % relaxation in the first 30 s hold after a 10 mm/s ramp (parameters.md)",
                   [f"{k} mm/s: {v['relaxation_in_hold_percent']:.1f} %" for k, v in runs.items()], 25.0 <= r <= 70.0)
    maxwell = [v["maxwell_at_36mm_N"] for v in runs.values()]
    spread = max(maxwell) - min(maxwell)
    worst_eq7 = max(v["maxwell_vs_eq7_max_abs_N"] for v in runs.values())
    claims.add("MX", "Fig. 15b", "\"the Maxwell force (obtained by subtracting the force responses achieved for "
               "V = 0 kV and V = 4 kV) can be effectively modeled as a velocity-independent term as expressed in "
               "equation (7)\"", "Maxwell force at the end of the 36 mm hold equal at every rate to 1e-3 N, and "
               "equal to eq. (7) along every run to 1e-3 N",
               [f"{min(maxwell):.4f} to {max(maxwell):.4f} N at 36 mm", f"worst difference from eq. 7 {worst_eq7:.2g} N"],
               spread <= 1e-3 and worst_eq7 <= 1e-3)


def work_cycle_claims(out: ScenarioOutput, claims: ClaimSet, E_breakdown: float | None = None) -> None:
    runs = out.summary["runs"]
    tension = [(k, v["min_F_f_opening_N"], v["min_F_f_closing_in_range_N"]) for k, v in runs.items()]
    claims.add("C1", "Figs. 16-17", "the film keeps its tension in the work cycles (6 kV opening, 0 V closing, "
               "peak speeds 0.4 to 10 mm/s)", "F_f > 0 over the whole opening and over 19-33 mm of the closing",
               [f"{k} mm/s: {o:.2f} / {c:.2f} N" for k, o, c in tension] + ["(smallest opening / closing F_f)"],
               all(o > 0 and c > 0 for _, o, c in tension))
    d = {k: v["delta_F_f_mean_N"] for k, v in runs.items()}
    vals = [d[k] for k in runs]
    falls = all(a > b for a, b in zip(vals, vals[1:]))
    holds = falls and all(d.get(k, -1.0) > 0 for k in ("0.4", "0.8")) and \
        ("10" in d and "0.4" in d and d["10"] <= 0.25 * d["0.4"])
    claims.add("C2", "Fig. 17", "\"the actuation force decreases as the velocity increases, eventually vanishing at "
               "some stage\"", "mean Delta F_f over 19-33 mm > 0 at 0.4 and 0.8 mm/s, falling strictly with the "
               "peak speed, at 10 mm/s at most a quarter of its 0.4 mm/s value",
               [f"{k} mm/s: {v:+.2f} N" for k, v in d.items()], holds)
    if E_breakdown is not None:
        E = max(v["max_E_field_V_m"] for v in runs.values())
        claims.add("EB", "Figs. 16-17", "the field at 6 kV and 36 mm stays below the film's breakdown field",
                   "largest field of the work cycles < film.E_breakdown",
                   [f"{E / 1e6:.0f} MV/m against {E_breakdown / 1e6:.0f} MV/m"], E < E_breakdown)


def thrust_claims(out: ScenarioOutput, claims: ClaimSet) -> None:
    s = out.summary
    ok = abs(s["on_thrust_mean_percent_of_F_ref"]) <= 10.0 and s["on_thrust_band_percent_of_F_ref"] <= 16.0
    claims.add("C3", "Fig. 18", "\"The actuator thrust in the ON-state (V = 6.0 kV) is approximately constant "
               "(about 0 N) over the range 19-33 mm when the maximum imposed velocity equals 0.8 mm/s\"",
               "ON thrust over 19-33 mm: |mean| <= 10 % and band <= 16 % of F_ref, the mean ON film force alone",
               [f"mean {s['on_thrust_mean_N']:+.3f} N ({s['on_thrust_mean_percent_of_F_ref']:+.1f} %)",
                f"band {s['on_thrust_band_N']:.3f} N ({s['on_thrust_band_percent_of_F_ref']:.1f} %)",
                f"F_ref {s['F_ref_N']:.2f} N"], ok)
    claims.add("C4", "Fig. 18", "the default work cycle runs within the model's domain", "no warning from the FMU "
               "(initialisation returns fmi2OK) in the 6 kV, 0.8 mm/s work cycle with the default frame",
               [f"{s['warnings']} warnings"], s["warnings"] == 0)


def electrical_claims(out: ScenarioOutput, claims: ClaimSet) -> None:
    s = out.summary
    tau, tau_m = s["charge_time_constant_measured_s"], s["charge_time_constant_model_s"]
    i, i_m = s["current_peak_A"], s["current_peak_model_A"]
    claims.add("EL", "electrical", "the film is an RC circuit with variable capacitance (eq. 4): after a voltage step "
               "the charge settles with the time constant R_E C_DE R_L / (R_E + R_L), the current starts at V_B / R_E",
               "measured time constant within 0.1 % of the model's, peak current within 1 %",
               [f"tau {1e3 * tau:.4f} ms (model {1e3 * tau_m:.4f} ms)", f"peak {1e3 * i:.2f} mA (V/R_E {1e3 * i_m:.2f} mA)"],
               abs(tau / tau_m - 1) <= 1e-3 and abs(i / i_m - 1) <= 1e-2)


def evaluate(outputs: Mapping[str, ScenarioOutput], E_breakdown: float | None = None) -> ClaimSet:
    """Every claim whose scenario is among the outputs."""
    claims = ClaimSet()
    if "cyclic" in outputs:
        cyclic_claims(outputs["cyclic"], claims)
    if "ramp-hold" in outputs:
        ramp_hold_claims(outputs["ramp-hold"], claims)
    if "work-cycle" in outputs:
        work_cycle_claims(outputs["work-cycle"], claims, E_breakdown)
    if "thrust" in outputs:
        thrust_claims(outputs["thrust"], claims)
    if "step-response" in outputs:
        electrical_claims(outputs["step-response"], claims)
    return claims
