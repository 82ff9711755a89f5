"""What `deasim identify` and `deasim predict` print and write: the fit
table, the constants with their intervals and correlations, the stability
range, and per test a figure of the data against the model with the
residuals."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Sequence

import numpy as np

from deasim.film.identify import Identification, SpecimenTest, TestMetrics, metrics
from deasim.film.library import FilmLaw


def metrics_table(rows: Sequence[TestMetrics]) -> str:
    lines = [f"{'test':<24} {'samples':>7} {'RMS % of peak':>13} {'peak error %':>12} {'loop area error %':>17}"]
    for m in rows:
        loop = "-" if m.loop_area_error_percent is None else f"{m.loop_area_error_percent:+.1f}"
        lines.append(f"{m.test:<24} {m.samples:>7} {m.rms_percent_of_peak:>13.2f} {m.peak_error_percent:>+12.2f} {loop:>17}")
    return "\n".join(lines)


def constants_table(result: Identification) -> str:
    lines = [f"{'constant':<14} {'value':>14} {'95 % interval':>16}"]
    for c in result.constants:
        hw = "undetermined" if math.isinf(c.half_width) else f"+- {c.half_width:.4g}"
        flag = "" if c.determined else "   <- not determined by these data"
        lines.append(f"{c.name:<14} {c.value:>14.6g} {hw:>16}{flag}")
    return "\n".join(lines)


def correlation_table(result: Identification) -> str:
    names = [c.name.split(".")[1] for c in result.constants]
    lines = ["correlations:", " " * 8 + "".join(f"{n:>8}" for n in names)]
    for n, row in zip(names, result.correlation):
        lines.append(f"{n:>8}" + "".join(f"{v:>8.2f}" for v in row))
    return "\n".join(lines)


def film_json(result: Identification, mode: str, tests: Sequence[SpecimenTest], ogden: int, prony: int) -> dict:
    """film.json: the constants under the FMU's parameter names ("values",
    what --params and Actuator(params=...) read), and how they were found."""
    return {
        "values": result.law.parameters(),
        "identification": {
            "mode": mode,
            "ogden_terms": ogden,
            "prony_terms": prony,
            "tests": [t.name for t in tests],
            "geometry": [{"gauge_length_m": t.geometry.gauge_length, "area_m2": t.geometry.area,
                          "prestretch": t.geometry.prestretch} for t in tests[:1]],
            "interval_95": {c.name: c.half_width if math.isfinite(c.half_width) else None for c in result.constants},
            "undetermined": [c.name for c in result.constants if not c.determined],
            "correlation": np.round(result.correlation, 4).tolist(),
            "metrics": [m.as_json() for m in result.metrics],
            "drucker_stable_stretch": list(result.stable_range),
            "warnings": result.warnings,
        },
    }


def start_values_ssv(values: dict[str, float]) -> str:
    """The constants as an SSP parameter-values file (SSP 1.0 .ssv), which
    FMI tools with SSP support (OMSimulator, FMPy's SSP reader, Dymola's
    SSP import) load as start values."""
    rows = "\n".join(f'    <ssv:Parameter name="{name}"><ssv:Real value="{value!r}"/></ssv:Parameter>'
                     for name, value in values.items())
    return ('<?xml version="1.0" encoding="UTF-8"?>\n'
            '<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
            'version="1.0" name="film">\n  <ssv:Parameters>\n' + rows + "\n  </ssv:Parameters>\n</ssv:ParameterSet>\n")


def write_figures(law: FilmLaw, tests: Sequence[SpecimenTest], out: Path, title: str) -> list[Path]:
    """Per test: force against time and against stretch, data and model,
    and the residuals in % of the test's peak."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    written = []
    for test in tests:
        m, model = metrics(law, test)
        d = test.data
        lam = 1.0 + d.displacement / test.geometry.gauge_length
        fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
        ax[0].plot(d.t, d.force, ".", ms=2, label="data")
        ax[0].plot(d.t, model, "-", lw=1, label="model")
        if d.t[-1] > 50 * max(d.t[1] - d.t[0], 1e-3):
            ax[0].set_xscale("symlog", linthresh=max(1.0, float(d.t[1] - d.t[0])))
        ax[0].set(xlabel="time [s]", ylabel="force [N]", title=f"{test.name} ({title})")
        ax[0].legend()
        ax[1].plot(lam, d.force, ".", ms=2)
        ax[1].plot(lam, model, "-", lw=1)
        ax[1].set(xlabel="stretch [1]", ylabel="force [N]", title=f"RMS {m.rms_percent_of_peak:.2f} % of peak")
        ax[2].plot(d.t, (model - d.force) / d.peak_force * 100.0, ".", ms=2)
        ax[2].axhline(0.0, color="k", lw=0.5)
        ax[2].set(xlabel="time [s]", ylabel="model - data [% of peak]", title="residuals")
        fig.tight_layout()
        path = out / f"{test.name}.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        written.append(path)
    return written


def write_json(path: Path, doc: object) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=2) + "\n")
