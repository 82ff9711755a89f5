"""`deasim identify` and `deasim predict`: the argument parsing and the
printout; the work is in identify.py and report.py."""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

from deasim.film.identify import SpecimenTest, identify, metrics, fit_samples
from deasim.film.labdata import read_test
from deasim.film.library import MODES, FilmLaw, Geometry
from deasim.film.report import (constants_table, correlation_table, film_json, metrics_table, start_values_ssv,
                                write_figures, write_json)
from deasim.runtime.parameters import load_parameters

MM = 1e-3
# the seed's actuator: x from 14 to 36 mm on a film of x_ref = 5 mm (parameters.json)
SEED_OPERATING_STRETCH = (14.0 / 5.0, 36.0 / 5.0)


class GeometryError(ValueError):
    """A geometry option missing or out of range."""


def add_geometry_options(sp: argparse.ArgumentParser) -> None:
    sp.add_argument("--mode", required=True, choices=tuple(MODES), help="the test's deformation")
    sp.add_argument("--gauge-length", type=float, required=True, metavar="MM", help="gauge length L0, mm")
    sp.add_argument("--area", type=float, metavar="MM2", help="unstretched cross-section normal to the load, mm^2")
    sp.add_argument("--width", type=float, metavar="MM", help="unstretched width, mm (with --thickness)")
    sp.add_argument("--thickness", type=float, metavar="MM", help="unstretched thickness, mm (with --width)")
    sp.add_argument("--prestretch", type=float, default=1.0, metavar="L",
                    help="width prestretch of a pure-shear specimen (default 1)")
    sp.add_argument("--quiet", action="store_true", help="no progress bar")


def geometry_of(args: argparse.Namespace) -> Geometry:
    def positive(name: str, v: float) -> float:
        if not (math.isfinite(v) and v > 0):
            raise GeometryError(f"--{name} {v:g} is out of range: allowed range is (0, inf)")
        return v
    if args.area is not None:
        if args.width is not None or args.thickness is not None:
            raise GeometryError("give either --area or --width with --thickness, not both")
        area = positive("area", args.area) * MM * MM
    elif args.width is not None and args.thickness is not None:
        area = positive("width", args.width) * positive("thickness", args.thickness) * MM * MM
    else:
        raise GeometryError("the cross-section is missing: give --area MM2, or --width MM and --thickness MM")
    if not (math.isfinite(args.prestretch) and args.prestretch >= 1.0):
        raise GeometryError(f"--prestretch {args.prestretch:g} is out of range: allowed range is [1, inf)")
    if args.mode != "pure-shear" and args.prestretch != 1.0:
        raise GeometryError(f"--prestretch {args.prestretch:g} is out of range for a {args.mode} test: "
                            "a width prestretch belongs to pure shear; allowed value is 1")
    return Geometry(args.mode, positive("gauge-length", args.gauge_length) * MM, area, args.prestretch)


def _tests(args: argparse.Namespace) -> list[SpecimenTest]:
    geometry = geometry_of(args)
    return [SpecimenTest(read_test(f), geometry) for f in args.tests]


def _geometry_line(g: Geometry) -> str:
    extra = f", width prestretch {g.prestretch:g}" if g.mode == "pure-shear" else ""
    return f"{g.mode} specimen: gauge length {g.gauge_length / MM:g} mm, cross-section {g.area / MM / MM:g} mm^2{extra}"


def cmd_identify(args: argparse.Namespace) -> int:
    tests = _tests(args)
    g = tests[0].geometry
    print(_geometry_line(g))
    print(f"law: Ogden p = {args.ogden}, Prony r = {args.prony} (eqs. 13-14), evaluated by the FMU's C (libdeafilm)")
    for t in tests:
        idx = fit_samples(t.data)
        print(f"  {t.name}: {t.data.t.size} samples, fit window {t.data.t[0]:g} to {t.data.t[-1]:g} s, "
              f"{idx.size} fit samples, peak {t.data.peak_force:.4g} N ({t.data.encoding})")
    print("weighting: each test's force error in units of its peak force, its fit samples averaged, so that "
          "every test weighs the same; samples: every one while the grips move, 40 per decade of a hold")
    bar = None
    if not args.quiet:
        from tqdm import tqdm
        bar = tqdm(total=1, desc="starts", unit="start", file=sys.stderr)

    def progress(k: int, n: int) -> None:
        if bar is not None:
            bar.total = n
            bar.update(1)

    started = time.perf_counter()
    result = identify(tests, args.ogden, args.prony, progress=progress, operating_stretch=SEED_OPERATING_STRETCH)
    if bar is not None:
        bar.close()
    seconds = time.perf_counter() - started
    print(f"fitted in {seconds:.1f} s from {len(result.starts)} starts (best cost {min(s.cost for s in result.starts):.6g}; "
          f"per start: {', '.join(f'{s.cost:.4g}' for s in result.starts)})")
    print(metrics_table(result.metrics))
    print(constants_table(result))
    print(correlation_table(result))
    lo, hi = result.stable_range
    print(f"Drucker stability of the fitted Ogden energy (uniaxial, equibiaxial, planar): stretch {lo:.3g} to {hi:.3g} "
          f"(scanned 0.05 to 20); the seed's actuator works at {SEED_OPERATING_STRETCH[0]:.3g} to "
          f"{SEED_OPERATING_STRETCH[1]:.3g}")
    for w in result.warnings:
        print(f"warning: {w}")
    doc = film_json(result, g.mode, tests, args.ogden, args.prony)
    doc["identification"]["seconds"] = round(seconds, 2)
    out = Path(args.out)
    write_json(out, doc)
    ssv = out.with_suffix(".ssv")
    ssv.write_text(start_values_ssv(result.law.parameters()))
    print(f"wrote {out} (the constants under the FMU's parameter names) and {ssv} (SSP start values)")
    if args.report:
        report = Path(args.report)
        figs = write_figures(result.law, tests, report, "fit")
        (report / "identify.txt").write_text("\n\n".join([metrics_table(result.metrics), constants_table(result),
                                                          correlation_table(result)] + result.warnings) + "\n")
        print(f"wrote {len(figs)} figures and identify.txt in {report}")
    return 0


def law_from_file(path: str) -> FilmLaw:
    values = load_parameters(path)
    try:
        return FilmLaw.from_parameters(values)
    except (KeyError, ValueError) as exc:
        raise ValueError(f"{path}: no film law in it ({exc})") from None


def cmd_predict(args: argparse.Namespace) -> int:
    law = law_from_file(args.film)
    tests = _tests(args)
    print(_geometry_line(tests[0].geometry))
    print(f"law from {args.film}: Ogden p = {law.ogden_terms}, Prony r = {law.prony_terms}")
    rows = [metrics(law, t)[0] for t in tests]
    print(metrics_table(rows))
    if args.json:
        write_json(Path(args.json), [m.as_json() for m in rows])
        print(f"wrote {args.json}")
    if args.report:
        figs = write_figures(law, tests, Path(args.report), "prediction")
        print(f"wrote {len(figs)} figures in {args.report}")
    return 0


def add_commands(sub: argparse._SubParsersAction) -> None:
    idf = sub.add_parser("identify", help="film constants from lab tests (uniaxial, pure-shear or equibiaxial)")
    idf.add_argument("tests", nargs="+", metavar="TEST.csv", help="time [s], displacement [mm], force [N]")
    add_geometry_options(idf)
    idf.add_argument("--ogden", type=int, default=2, metavar="P", help="Ogden terms, 1 to 3 (default 2, as the seed)")
    idf.add_argument("--prony", type=int, default=2, metavar="R", help="Prony terms, 1 to 4 (default 2, as the seed)")
    idf.add_argument("--out", required=True, metavar="FILM.json")
    idf.add_argument("--report", metavar="DIR", help="figures per test and the tables")
    idf.set_defaults(func=cmd_identify)

    pr = sub.add_parser("predict", help="run an identified film over other tests: errors and figures")
    pr.add_argument("film", metavar="FILM.json")
    pr.add_argument("tests", nargs="+", metavar="TEST.csv")
    add_geometry_options(pr)
    pr.add_argument("--json", metavar="FILE", help="per-test metrics as JSON")
    pr.add_argument("--report", metavar="DIR", help="figures per test")
    pr.set_defaults(func=cmd_predict)
