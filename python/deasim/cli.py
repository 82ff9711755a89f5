"""Command line: deasim (or python -m deasim) with the commands
run (a named scenario), demo (the seed's main experiment and its claims),
paper (every experiment of the seed, with a report page), reference
(compare with or rewrite the committed reference results), crosscheck (an
FMI cross-check folder), design (the compliant frame and its hinges), sweep
(parameter studies on Dask), fit (film constants from measured data) and
bench (benchmarks), identify and predict (film constants from lab tests,
and their predictions)."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from deasim.runtime.actuator import Actuator, FMUError, load_parameters
from deasim.experiments.scenarios import MM, SCENARIOS, ScenarioOutput, phase


class UsageError(Exception):
    """A bad command-line value: reported in one line, exit code 2."""


def parse_param(text: str) -> tuple[str, Any]:
    if "=" not in text:
        raise UsageError(f"--param {text!r}: expected NAME=VALUE, e.g. --param elec.R_E=2e5")
    name, value = text.split("=", 1)
    value = value.strip()
    if value.lower() in ("true", "false"):
        return name.strip(), value.lower() == "true"
    try:
        return name.strip(), float(value)
    except ValueError:
        raise UsageError(f"--param {name}: value {value!r} is not a number or true/false") from None


def command_params(args: argparse.Namespace) -> dict[str, Any]:
    """--params FILE then every --param NAME=VALUE."""
    params: dict[str, Any] = {}
    if getattr(args, "params", None):
        params.update(load_parameters(args.params))
    for p in getattr(args, "param", None) or []:
        k, v = parse_param(p)
        params[k] = v
    return params


def make_load_actuator(args: argparse.Namespace) -> Any:
    from deasim.runtime.load import LoadActuator

    return LoadActuator(getattr(args, "load_fmu", None), params=command_params(args), fmi=getattr(args, "fmi", None))


def make_actuator(args: argparse.Namespace) -> Actuator:
    params = command_params(args)
    return Actuator(getattr(args, "fmu", None), params=params, fmi=getattr(args, "fmi", None),
                    interface=getattr(args, "interface", "cs"))


def format_summary(summary: dict[str, Any], indent: int = 2) -> str:
    lines: list[str] = []

    def walk(d: dict[str, Any], depth: int) -> None:
        for k, v in d.items():
            pad = " " * (indent * depth)
            if isinstance(v, dict):
                lines.append(f"{pad}{k}:")
                walk(v, depth + 1)
            elif isinstance(v, float):
                lines.append(f"{pad}{k}: {v:.6g}")
            elif isinstance(v, list):
                lines.append(f"{pad}{k}: " + ", ".join(f"{x:.6g}" if isinstance(x, float) else str(x) for x in v))
            else:
                lines.append(f"{pad}{k}: {v}")

    walk(summary, 1)
    return "\n".join(lines)


def all_scenarios() -> dict[str, Any]:
    from deasim.experiments.load_scenarios import LOAD_SCENARIOS

    return {**SCENARIOS, **LOAD_SCENARIOS}


def run_scenario(name: str, act: Any, out_dir: Path, quiet: bool, **kwargs: Any) -> ScenarioOutput:
    scenario = all_scenarios()[name]
    result = scenario(act, progress=not quiet, **kwargs)
    out_dir.mkdir(parents=True, exist_ok=True)
    csv_path = result.write_csv(out_dir / f"{name}.csv")
    (out_dir / f"{name}_summary.json").write_text(json.dumps(result.summary, indent=2) + "\n")
    figs = scenario.figures(result, out_dir)
    print(f"{name}: {csv_path}")
    for f in figs:
        print(f"  figure {f}")
    print(format_summary(result.summary))
    for w in sorted(set(sum((r.meta.get("warnings", []) for r in result.runs.values()), []))):
        print(f"  FMU warning: {w}")
    return result


def thrust_table(out: ScenarioOutput, step_mm: float = 1.0) -> str:
    r = out.runs["thrust"]
    t_open = r.meta["t_open"]
    op, cl = phase(r, 0.0, t_open), phase(r, t_open, r["time"][-1])
    xs = np.arange(14.0, 36.0 + 1e-9, step_mm)
    rows = ["   x (mm)   F_a ON (N)  F_a OFF (N)   F_f ON (N)  F_f OFF (N)"]
    xo, xc = r["x"][op] / MM, r["x"][cl] / MM
    oo, oc = np.argsort(xo), np.argsort(xc)
    for x in xs:
        vals = [np.interp(x, xo[oo], r[n][op][oo]) for n in ("F_a",)] + \
               [np.interp(x, xc[oc], r[n][cl][oc]) for n in ("F_a",)] + \
               [np.interp(x, xo[oo], r["F_f"][op][oo]), np.interp(x, xc[oc], r["F_f"][cl][oc])]
        rows.append(f"{x:9.1f}" + "".join(f"{v:13.4f}" for v in vals))
    return "\n".join(rows)


def cmd_run(args: argparse.Namespace) -> int:
    scenarios = all_scenarios()
    if args.name not in scenarios:
        raise UsageError(f"unknown scenario {args.name!r}; scenarios are {', '.join(scenarios)}")
    if scenarios[args.name].driver == "load":
        with make_load_actuator(args) as act:
            run_scenario(args.name, act, Path(args.out), args.quiet)
        return 0
    with make_actuator(args) as act:
        run_scenario(args.name, act, Path(args.out), args.quiet)
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    from deasim.experiments.paper import all_claims, summary_lines

    out = Path(args.out)
    with make_actuator(args) as act:
        v = 6000.0
        print(f"== work cycles at the defaults ({v / 1000:g} kV opening 14 -> 36 mm, closing at 0 V; seed Figs. 16-17)")
        outputs = {"work-cycle": run_scenario("work-cycle", act, out, args.quiet)}
        print(f"\n== thrust with the frame ({v / 1000:g} kV, 0.8 mm/s peak speed; seed Fig. 18)")
        res = outputs["thrust"] = run_scenario("thrust", act, out, args.quiet)
        print("\nthrust over the stroke:")
        print(thrust_table(res))
        s = res.summary
        print(f"\nON-state thrust over {s['x_range_mm'][0]:g}-{s['x_range_mm'][1]:g} mm: "
              f"{s['on_thrust_mean_N']:.3f} N, band {s['on_thrust_band_N']:.3f} N "
              f"({s['on_thrust_band_percent_of_F_ref']:.1f} % of the film's {s['F_ref_N']:.2f} N)")
        for name in ("cyclic", "ramp-hold", "step-response"):
            print(f"\n== {SCENARIOS[name].title}")
            outputs[name] = run_scenario(name, act, out, args.quiet)
        print("\n== the seed's claims")
        for line in summary_lines(all_claims(act, outputs)):
            print(line)
        print(f"\nfigures and CSVs in {out.resolve()}")
    return 0


def cmd_paper(args: argparse.Namespace) -> int:
    from deasim.experiments.paper import summary_lines, write_paper

    with make_actuator(args) as act:
        page, claims = write_paper(args.out, act, progress=not args.quiet)
    for line in summary_lines(claims):
        print(line)
    print(f"report: {page.resolve()}")
    return 0


def cmd_reference(args: argparse.Namespace) -> int:
    from deasim.experiments.reference import REFERENCE_DIR, REL_TOL, check_all

    names = args.names or list(SCENARIOS)
    for n in names:
        if n not in SCENARIOS:
            raise UsageError(f"unknown scenario {n!r}; scenarios are {', '.join(SCENARIOS)}")
    report = check_all(names, update=args.update)
    if args.update:
        for n in names:
            print(f"rewrote {REFERENCE_DIR / (n + '.csv')}")
        return 0
    bad = 0
    for n, problems in report.items():
        if problems:
            bad += 1
            print(f"{n}: {len(problems)} difference(s) beyond {REL_TOL:g} of range:")
            for p in problems[:20]:
                print(f"  {p}")
        else:
            print(f"{n}: matches {REFERENCE_DIR / (n + '.csv')} within {REL_TOL:g} of each signal's range")
    if bad:
        print("If the change is intended, regenerate with `python -m deasim reference --update` and commit the CSVs.")
    return 1 if bad else 0


def cmd_crosscheck(args: argparse.Namespace) -> int:
    from deasim.experiments.reference import write_crosscheck

    folder = write_crosscheck(args.dir, dt=args.step)
    print(f"cross-check folder written: {folder.resolve()}")
    for f in sorted(folder.iterdir()):
        print(f"  {f.name}")
    return 0


def cmd_design(args: argparse.Namespace) -> int:
    from deasim.experiments.figures import design_figures
    from deasim.tools.frame_design import band_against_speed, design_frame

    if args.state not in ("on", "off"):
        raise UsageError(f"--state {args.state!r}: allowed values are on and off")
    film = load_parameters(args.params) if args.params else {}
    for p in args.param or []:
        k, v = parse_param(p)
        film[k] = v
    rng = (args.range[0] * MM, args.range[1] * MM)
    print(f"designing the frame: {args.voltage:g} V, {args.range[0]:g}-{args.range[1]:g} mm, "
          f"{args.speed:g} mm/s peak, {args.state.upper()} state, links <= {args.max_link:g} mm"
          + (f", target {args.target:g} N" if args.target is not None else ", target free")
          + (f", thrust >= {args.min_thrust:g} N" if args.min_thrust is not None else ""))
    d = design_frame(film, voltage=args.voltage, x_range=rng, v_max=args.speed * MM, state=args.state,
                     target=args.target, max_link=args.max_link * MM, maxiter=args.maxiter, fmu=args.fmu,
                     allowable=args.allowable * 1e6, min_thrust=args.min_thrust)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    d.to_json(out, {k: v for k, v in film.items() if not k.startswith("frame.")})
    print(f"frame: r_c = {1e3 * d.values['frame.r_c']:.3f} mm, r_r = {1e3 * d.values['frame.r_r']:.3f} mm, "
          f"r_s0 = {1e3 * d.values['frame.r_s0']:.3f} mm, K = {d.values['frame.K1']:.5g}, "
          f"{d.values['frame.K2']:.5g}, {d.values['frame.K3']:.5g} N.m/rad")
    f_ref = d.settings["F_ref_N"]
    print(f"thrust from the FMU run with this frame: mean {d.mean_N:.4f} N ({100 * d.mean_N / f_ref:+.1f} %), band "
          f"{d.band_N:.4f} N ({100 * d.band_N / f_ref:.1f} % of the film's mean force F_ref = {f_ref:.3f} N), "
          f"min {d.min_N:.4f} N, max {d.max_N:.4f} N (search estimate {d.search_band_N:.4f} N)")
    print(f"search: {d.seconds:.1f} s, {d.evaluations} linkage evaluations")
    print("hinges (two close-wound springs per joint, eq. 39):")
    for h in d.hinges:
        dims = (f"wire {h.wire_d_mm} mm, outer diameter {h.outer_D_mm:.2f} mm, coil {h.coil_length_mm:.2f} mm "
                f"({h.coils:.1f} coils), stress {h.stress_MPa:.0f} MPa" if h.wire_d_mm else "")
        print(f"  {h.joint}: K = {h.K:.5g} N.m/rad, largest rotation {math.degrees(h.theta_max):.1f} deg: "
              f"{'OK' if h.ok else 'FAILS'} {dims} ({h.reason})")
    speeds = band_against_speed(film, d.values, args.voltage, rng, args.state, fmu=args.fmu)
    figs = design_figures(d, film, speeds, out.parent)
    print("band against peak speed: " + ", ".join(f"{s:g} mm/s: {b:.3f} N" for s, b, _ in speeds))
    print(f"wrote {out}" + "".join(f"\n  figure {f}" for f in figs))
    failed = [h.joint for h in d.hinges if not h.ok]
    if failed:
        print(f"design FAILED: no buildable hinge for {', '.join(failed)} (exit status 3)")
        return 3
    print("design succeeded: every joint is a buildable spring hinge or a plain pivot (exit status 0)")
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from deasim.tools.sweep import describe, require_dask, sweep

    try:
        require_dask()
    except ModuleNotFoundError as exc:
        raise UsageError(str(exc)) from None

    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers {args.workers}: allowed range is integers >= 1")
    where = f"the scheduler at {args.scheduler}" if args.scheduler else \
        f"a local Dask cluster of {args.workers or os.cpu_count()} worker processes"
    print(f"sweep {args.spec} on {where}")
    from deasim.tools.sweep import Spec

    spec = Spec.load(args.spec)
    extra = command_params(args)
    spec.params.update(extra)
    rows, wall = sweep(args.spec, args.out, args.scheduler, args.workers, args.fmu, progress=not args.quiet,
                       params=extra)
    print(describe(spec, rows))
    print(f"wall time {wall:.2f} s for {len(rows)} runs ({wall / max(len(rows), 1) * 1e3:.1f} ms per run)")
    if args.speedup:
        one_rows, one = sweep(args.spec, Path(args.out) / "one-worker", None, 1, args.fmu, progress=not args.quiet,
                              params=extra)
        same = all(a.get(k) == b.get(k) or (isinstance(a.get(k), float) and math.isnan(a[k]) and math.isnan(b[k]))
                   for a, b in zip(rows, one_rows) for k in a if k != "worker_pid")
        print(f"with 1 worker: {one:.2f} s; speed-up {one / wall:.2f} with "
              f"{args.workers or os.cpu_count()} workers; results identical: {same}")
    print(f"results in {Path(args.out).resolve()}: results.csv, results.parquet (with pyarrow), "
          "one figure per varied parameter")
    return 0


def cmd_fit(args: argparse.Namespace) -> int:
    from deasim.tools.fit import FILM_KEYS, Measurement, fit_figures, fit_film

    fixed: dict[str, Any] = {}
    for p in args.param or []:
        k, v = parse_param(p)
        if k in FILM_KEYS:
            raise UsageError(f"--param {k}: this constant is fitted; give only the geometry and fixed constants")
        fixed[k] = v
    elastic, relax = Measurement.read(args.elastic), Measurement.read(args.relaxation)
    validate = [Measurement.read(v) for v in args.validate or []]
    print(f"fitting {', '.join(FILM_KEYS)}\n  elastic step on {args.elastic}, relaxation on {args.relaxation}"
          + (f", validating on {', '.join(args.validate)}" if validate else ""))
    res = fit_film(elastic, relax, validate, fixed, fmu=args.fmu, starts=args.starts)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    res.to_json(out, fixed)
    print(f"{'constant':>14} {'two-step':>12} {'refined':>12} {'std error':>10}")
    for k in res.std_errors:
        two = res.two_step.get(k, float(fixed.get(k, float("nan"))))
        print(f"{k:>14} {two:12.5g} {res.values[k]:12.5g} {res.std_errors[k]:10.3g}")
    print("RMS error (N, % of the file's force range):")
    for m in [elastic, relax] + validate:
        two, ref = res.rms["two_step"][m.name], res.rms["refined"][m.name]
        role = "validation" if m in validate else "fit"
        print(f"  {m.name} ({role}): two-step {two['rms_N']:.4f} N ({two['rms_percent_of_range']:.2f} %), "
              f"refined {ref['rms_N']:.4f} N ({ref['rms_percent_of_range']:.2f} %)")
    print(f"fit took {res.seconds:.1f} s and {res.fmu_runs} FMU runs; wrote {out}")
    for f in fit_figures(fixed, res, [elastic, relax] + validate, out.parent, args.fmu):
        print(f"  figure {f}")
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from deasim.tools.bench import main as bench_main

    return bench_main(args)


def add_global_options(p: argparse.ArgumentParser, defaults: bool) -> None:
    """The options of every command, before the command or after it: the
    subcommand's copies leave a value given before it alone (SUPPRESS)."""
    def d(value: Any) -> Any:
        return value if defaults else argparse.SUPPRESS
    p.add_argument("--fmu", default=d(None),
                   help="path of a ConstantForceDEA FMU (default: $DEASIM_FMU, else the one the package carries)")
    p.add_argument("--load-fmu", default=d(None), help="path of a ConstantForceDEA_Load FMU for the load scenarios "
                   "(default: $DEASIM_LOAD_FMU, else the packaged one)")
    p.add_argument("--fmi", type=int, choices=(2, 3), default=d(None),
                   help="FMI version of the packaged FMU for run, demo and paper (default 2; a --fmu file has its own)")
    p.add_argument("--interface", choices=("cs", "me"), default=d("cs"),
                   help="run, demo and paper on Co-Simulation (the FMU's CVODE) or Model Exchange (fmpy's CVODE)")
    p.add_argument("--debug", action="store_true", default=d(False),
                   help="a failure prints its traceback (otherwise one line and exit status 1)")


def _common(sp: argparse.ArgumentParser) -> None:
    """The options every run command takes."""
    sp.add_argument("--param", action="append", metavar="NAME=VALUE", help="set one FMU parameter (repeatable)")
    sp.add_argument("--params", metavar="FILE.json", help="parameters in the form of parameters.json")
    sp.add_argument("--quiet", action="store_true", help="no progress bar")


def _add_run_commands(sub: Any) -> None:
    """run, demo, paper, reference, crosscheck: the seed's scenarios and experiments."""
    r = sub.add_parser("run", help="run a named scenario: " + "; ".join(f"{k} ({v.title})" for k, v in all_scenarios().items()))
    r.add_argument("name")
    r.add_argument("--out", default="out", help="output folder (default: out/)")
    _common(r)
    r.set_defaults(func=cmd_run)

    d = sub.add_parser("demo", help="the seed's work cycles and thrust at the defaults, figures and the claims table")
    d.add_argument("--out", default="out/demo")
    _common(d)
    d.set_defaults(func=cmd_demo)

    pa = sub.add_parser("paper", help="every experiment of the seed: one PNG per figure, CSVs, index.html")
    pa.add_argument("--out", default="out/paper")
    _common(pa)
    pa.set_defaults(func=cmd_paper)

    ref = sub.add_parser("reference", help="compare the scenarios with the committed references (deasim/data/reference/*.csv) (--update rewrites them)")
    ref.add_argument("names", nargs="*", help="scenarios (default: all)")
    ref.add_argument("--update", action="store_true", help="regenerate the reference CSVs on purpose")
    ref.set_defaults(func=cmd_reference)

    cc = sub.add_parser("crosscheck", help="write an FMI cross-check folder another tool can replay")
    cc.add_argument("dir")
    cc.add_argument("--step", type=float, default=0.01, help="communication step (s)")
    cc.set_defaults(func=cmd_crosscheck)


def _add_design_command(sub: Any) -> None:
    """design: the compliant frame for a flat thrust."""
    ds = sub.add_parser("design", help="design the compliant frame for a flat thrust and dimension its hinges")
    ds.add_argument("--voltage", type=float, default=6000.0, help="V (default 6000, as in the seed)")
    ds.add_argument("--range", type=float, nargs=2, default=(19.0, 33.0), metavar=("X_MIN", "X_MAX"), help="mm")
    ds.add_argument("--speed", type=float, default=0.8, help="peak speed of the opening, mm/s (default 0.8)")
    ds.add_argument("--state", default="on", help="on (opening under voltage) or off (closing at 0 V)")
    ds.add_argument("--target", type=float, default=None, help="thrust to aim at, N (default: free)")
    ds.add_argument("--min-thrust", type=float, default=None, help="keep F_a >= this over the range, N")
    ds.add_argument("--max-link", type=float, default=60.0, help="longest link, mm (default 60)")
    ds.add_argument("--allowable", type=float, default=1000.0, help="allowable bending stress, MPa (default 1000)")
    ds.add_argument("--maxiter", type=int, default=60, help="generations of the global search")
    ds.add_argument("--params", metavar="FILM.json", help="film parameters (default: the FMU's)")
    ds.add_argument("--param", action="append", metavar="NAME=VALUE")
    ds.add_argument("--out", required=True, metavar="FRAME.json")
    ds.set_defaults(func=cmd_design)


def _add_sweep_command(sub: Any) -> None:
    """sweep: parameter sweeps and Monte Carlo studies on Dask."""
    sw = sub.add_parser("sweep", help="parameter sweep or Monte Carlo study on Dask")
    sw.add_argument("spec", metavar="SPEC.json")
    sw.add_argument("--scheduler", metavar="ADDRESS", help="a dask.distributed scheduler (default: a local cluster)")
    sw.add_argument("--workers", type=int, default=None, help="local worker processes (default: one per core)")
    sw.add_argument("--out", required=True, metavar="RESULTS")
    sw.add_argument("--quiet", action="store_true", help="no progress bar")
    sw.add_argument("--speedup", action="store_true", help="run again with 1 worker and print the speed-up")
    sw.add_argument("--params", metavar="FILE.json", help="base parameters over the SPEC's (a film from deasim identify)")
    sw.add_argument("--param", action="append", metavar="NAME=VALUE", help="one base parameter (repeatable)")
    sw.set_defaults(func=cmd_sweep)


def _add_fit_command(sub: Any) -> None:
    """fit: the film from measured force data on the seed's rig."""
    ft = sub.add_parser("fit", help="identify the film's constants from measured force data (seed eq. 40, refined)")
    ft.add_argument("--elastic", required=True, metavar="FAST.csv", help="the fast (10 mm/s) ramp-hold test")
    ft.add_argument("--relaxation", required=True, metavar="RAMPHOLD.csv", help="a slower ramp-hold test")
    ft.add_argument("--validate", action="append", metavar="MORE.csv", help="a test to predict (repeatable)")
    ft.add_argument("--param", action="append", metavar="NAME=VALUE", help="geometry or a fixed constant")
    ft.add_argument("--starts", type=int, default=4, help="starts of the joint refinement (default 4)")
    ft.add_argument("--out", required=True, metavar="FITTED.json")
    ft.set_defaults(func=cmd_fit)


def _add_bench_command(sub: Any) -> None:
    """bench: the cost of a step."""
    b = sub.add_parser("bench", help="cost of fmi2DoStep on the default work cycle")
    b.add_argument("--repeats", type=int, default=5)
    b.add_argument("--fit", action="store_true", help="also time a whole fit of the acceptance size")
    b.set_defaults(func=cmd_bench)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="deasim", description="Constant-force DEA simulations through the ConstantForceDEA FMU")
    from deasim import __version__

    p.add_argument("--version", action="version", version=f"deasim {__version__}")
    add_global_options(p, defaults=True)
    after = argparse.ArgumentParser(add_help=False)
    add_global_options(after, defaults=False)
    sub = p.add_subparsers(dest="command", required=True)
    add_parser = sub.add_parser

    def add_with_globals(name: str, **kwargs: Any) -> argparse.ArgumentParser:
        return add_parser(name, parents=[after], **kwargs)

    sub.add_parser = add_with_globals  # type: ignore[method-assign]

    _add_run_commands(sub)
    _add_design_command(sub)
    _add_sweep_command(sub)
    _add_fit_command(sub)
    from deasim.film.commands import add_commands as add_film_commands

    add_film_commands(sub)
    _add_bench_command(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Exit status 0 on success, 2 for a usage error (a bad option, value or
    input file: argparse's own and ours), 1 for a failure (the FMU refused,
    a run failed); a traceback only with --debug."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except UsageError as exc:
        print(f"deasim: error: {exc}", file=sys.stderr)
        return 2
    except (ValueError, FileNotFoundError) as exc:
        if args.debug:
            raise
        print(f"deasim: error: {exc}", file=sys.stderr)
        return 2
    except FMUError as exc:
        if args.debug:
            raise
        print(f"deasim: the FMU refused: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("deasim: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 (a failure: one line unless --debug)
        if args.debug:
            raise
        print(f"deasim: failed: {type(exc).__name__}: {exc} (run with --debug for the traceback)", file=sys.stderr)
        return 1
