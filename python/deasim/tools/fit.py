"""Identification of the film's constants from measured force data (seed,
"Fitting of the model constants", eq. 40), and a joint refinement through
the FMU that removes the bias of the seed's two-step procedure.

Input CSVs have the header time,x,V_B,F_f (SI: s, m, V, N), optionally i_B
(A): a film specimen's force log with the frame disabled, as the seed's rig
records it.  The seed's procedure: (1) the Ogden constants from the fast
(10 mm/s) ramp treated as purely elastic, (2) the Prony constants by
minimising the integral square error over the ramp-hold test with the Ogden
constants fixed (eq. 40).  Then all eight constants together, on all the
given data, through the FMU (the QLV history included), from several starts.
"""

from __future__ import annotations

import csv
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from scipy.optimize import least_squares

from deasim.experiments import seed_equations as eq
from deasim.runtime.actuator import Actuator, FMUError, PreparedInputs
from deasim.runtime.profiles import MotionProfile, VoltageProfile

FILM_KEYS = ("ogden.mu1", "ogden.alpha1", "ogden.mu2", "ogden.alpha2",
             "prony.c1", "prony.nu1", "prony.c2", "prony.nu2")
# fitted too when a file has a current column i_B (log-parametrised, positive)
ELEC_KEYS = ("film.eps_r", "elec.R_E", "elec.R_L")
ELEC_BOUNDS = (np.log([1.0, 1.0, 1e6]), np.log([100.0, 1e9, 1e16]))


@dataclass
class Measurement:
    name: str
    t: np.ndarray
    x: np.ndarray
    V: np.ndarray
    F: np.ndarray
    i: np.ndarray | None = None

    @classmethod
    def read(cls, path: str | Path) -> "Measurement":
        path = Path(path)
        with open(path, newline="") as fh:
            reader = csv.DictReader(fh)
            need = ("time", "x", "V_B", "F_f")
            if reader.fieldnames is None or any(n not in reader.fieldnames for n in need):
                raise ValueError(f"{path}: the header must hold time,x,V_B,F_f (and optionally i_B); it is {reader.fieldnames}")
            rows = list(reader)
        if len(rows) < 10:
            raise ValueError(f"{path}: {len(rows)} rows is too few to fit")
        col = {n: np.array([float(r[n]) for r in rows]) for n in reader.fieldnames if n in need + ("i_B",)}
        if np.any(np.diff(col["time"]) <= 0):
            raise ValueError(f"{path}: time must increase strictly")
        for n, v in col.items():
            if not np.all(np.isfinite(v)):
                raise ValueError(f"{path}: column {n} has non-finite values")
        return cls(path.stem, col["time"], col["x"], col["V_B"], col["F_f"], col.get("i_B"))

    def write(self, path: str | Path) -> Path:
        path = Path(path)
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["time", "x", "V_B", "F_f"] + (["i_B"] if self.i is not None else []))
            for k in range(self.t.size):
                w.writerow([repr(float(self.t[k])), repr(float(self.x[k])), repr(float(self.V[k])), repr(float(self.F[k]))]
                           + ([repr(float(self.i[k]))] if self.i is not None else []))
        return path

    def thinned(self, every: int) -> "Measurement":
        sl = slice(None, None, max(1, every))
        idx = np.arange(self.t.size)[sl]
        if idx[-1] != self.t.size - 1:
            idx = np.append(idx, self.t.size - 1)
        return Measurement(self.name, self.t[idx], self.x[idx], self.V[idx], self.F[idx],
                           None if self.i is None else self.i[idx])


def profiles_of(m: Measurement) -> tuple[MotionProfile, VoltageProfile]:
    motion = MotionProfile.from_samples(m.t, m.x)
    volts = VoltageProfile(float(m.V[0]))
    for k in range(1, m.t.size):
        if m.V[k] != m.V[k - 1]:
            volts.set(float(m.t[k]), float(m.V[k]))
    return motion, volts


class Simulator:
    """Runs measurements through the FMU with trial constants; counts runs."""

    def __init__(self, fixed: dict[str, Any], fmu: str | Path | None = None, tolerance: float = 1e-8) -> None:
        # tolerance 1e-8: CVODE works at a tenth of it (1e-9), far below the
        # finite-difference steps of the fit (1e-4)
        self.fixed = {"frame.enabled": False, **fixed}
        self.act = Actuator(fmu, tolerance=tolerance)
        self.runs = 0
        # each measurement's inputs, prepared once: a fit runs the same
        # measurements thousands of times (keyed by identity, the measurement
        # kept with its entry)
        self._prepared: dict[int, tuple[Measurement, PreparedInputs]] = {}

    def prepared(self, m: Measurement) -> PreparedInputs:
        entry = self._prepared.get(id(m))
        if entry is None or entry[0] is not m:
            motion, volts = profiles_of(m)
            entry = self._prepared[id(m)] = (m, self.act.prepare(motion, volts, grid=m.t))
        return entry[1]

    def force(self, m: Measurement, film: dict[str, float]) -> np.ndarray:
        return self.force_and_current(m, film)[0]

    def force_and_current(self, m: Measurement, film: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
        prepared = self.prepared(m)
        self.runs += 1
        with self.act.overridden({**self.fixed, **film}):
            res = self.act.run_prepared(prepared, outputs=["F_f", "i_B"])
        return res["F_f"], res["i_B"]

    def close(self) -> None:
        self.act.close()


# -- parameters in an unconstrained space that keeps the model physical --------------
# mu_p, alpha_p > 0 (each Ogden term increasing: a stable elastic response), nu_i > 0,
# c_i >= 0 with c1 + c2 < 1 (c0 > 0), nu1 > nu2 (branch 1 the faster, no label swap)


def to_z(p: dict[str, float]) -> np.ndarray:
    c1, c2 = p["prony.c1"], p["prony.c2"]
    ct = min(max(c1 + c2, 1e-9), 1 - 1e-9)
    share = min(max(c1 / max(c1 + c2, 1e-12), 1e-9), 1 - 1e-9)
    return np.array([math.log(p["ogden.mu1"]), math.log(p["ogden.alpha1"]), math.log(p["ogden.mu2"]),
                     math.log(p["ogden.alpha2"]), _logit(ct), _logit(share), math.log(p["prony.nu1"]),
                     math.log(p["prony.nu1"] / p["prony.nu2"])])


def from_z(z: np.ndarray) -> dict[str, float]:
    ct, share = _sig(z[4]), _sig(z[5])
    nu1 = math.exp(z[6])
    return {"ogden.mu1": math.exp(z[0]), "ogden.alpha1": math.exp(z[1]), "ogden.mu2": math.exp(z[2]),
            "ogden.alpha2": math.exp(z[3]), "prony.c1": ct * share, "prony.c2": ct * (1 - share),
            "prony.nu1": nu1, "prony.nu2": nu1 / math.exp(z[7])}


Z_BOUNDS = (np.array([math.log(1e-2), math.log(0.05), math.log(1e-6), math.log(0.05), -12, -12, math.log(1e-3), 1e-3]),
            np.array([math.log(1e8), math.log(30.0), math.log(1e8), math.log(30.0), 12, 12, math.log(1e3), math.log(1e5)]))


def _logit(u: float) -> float:
    return math.log(u / (1 - u))


def _sig(v: float) -> float:
    return 1 / (1 + math.exp(-v))


# -- step 1 of the seed: the fast ramp as a purely elastic response ---------------------


def elastic_fit(m: Measurement, geom: dict[str, float], starts: int = 6, seed: int = 0) -> dict[str, float]:
    """Ogden constants from the loading part of the fast ramp, taken as the
    instantaneous response F = z'y'/lambda sigma_e(lambda) + F_em (eq. 13, 23)."""
    up = np.flatnonzero(np.diff(m.x) > 0)
    if up.size < 5:
        raise ValueError(f"{m.name}: no loading ramp (x increasing) to fit the elastic response on")
    k0, k1 = up[0], up[-1] + 1
    end = k0 + int(np.argmax(m.x[k0:k1 + 1]))
    sel = slice(k0, end + 1)
    x, F, V = m.x[sel], m.F[sel], m.V[sel]
    lam = eq.stretch(x, geom)
    area = eq.force_from_stress(x, 1.0, geom)  # z'y'/lambda (eq. 23)
    F_em = eq.maxwell_force(eq.quasi_static_charge(x, V, geom), x, geom)  # eq. (7), quasi-static charge
    target = (F - F_em) / area  # the elastic stress the ramp is taken to show
    ogden = dict(geom)

    def resid(w: np.ndarray) -> np.ndarray:
        ogden.update(zip(("ogden.mu1", "ogden.alpha1", "ogden.mu2", "ogden.alpha2"), np.exp(w)))
        return (eq.ogden_stress(lam, ogden) - target) / np.ptp(target)

    rng = np.random.default_rng(seed)
    best = None
    for j in range(starts):
        w0 = np.log([1e5, 2.0, 10.0, 6.0]) + (0 if j == 0 else rng.normal(0, [1.0, 0.3, 2.0, 0.3]))
        r = least_squares(resid, w0, bounds=(Z_BOUNDS[0][:4], Z_BOUNDS[1][:4]), x_scale="jac")
        if best is None or r.cost < best.cost:
            best = r
    mu1, a1, mu2, a2 = np.exp(best.x)
    return {"ogden.mu1": float(mu1), "ogden.alpha1": float(a1), "ogden.mu2": float(mu2), "ogden.alpha2": float(a2)}


# -- the fit --------------------------------------------------------------------------

def params_of(z: np.ndarray) -> dict[str, float]:
    """Constants from the search vector: the eight film constants, then (when
    the data hold currents) log eps_r, log R_E, log R_L."""
    p = from_z(z[:8])
    if z.size > 8:
        p.update({k: float(math.exp(v)) for k, v in zip(ELEC_KEYS, z[8:])})
    return p


def joint_residuals(sim: Simulator, data: Sequence[Measurement], z: np.ndarray) -> np.ndarray:
    """Force errors of every file, each normalised by its range and length
    (so each test weighs the same: the integral square error of eq. 40 per
    test); with a current column, its errors likewise."""
    p = params_of(z)
    parts = []
    for m in data:
        n_i = m.t.size if (m.i is not None and z.size > 8) else 0
        try:
            F, i = sim.force_and_current(m, p)
            parts.append((F - m.F) / (np.ptp(m.F) * math.sqrt(m.t.size)))
            if n_i:
                parts.append((i - m.i) / (max(float(np.ptp(m.i)), 1e-30) * math.sqrt(n_i)))
        except FMUError:
            parts.append(np.full(m.t.size + n_i, 1e3))
    return np.concatenate(parts)


@dataclass(frozen=True)
class RefineJob:
    """One start of the joint refinement, as a worker process receives it:
    plain data, picklable, so that a pool works with any start method
    (fork on Linux, spawn on macOS and Windows)."""

    fixed: dict[str, Any]
    fmu: str | None
    data: tuple[Measurement, ...]
    bounds: tuple[np.ndarray, np.ndarray]
    max_nfev: int = 40

    def __call__(self, z0: np.ndarray) -> tuple[np.ndarray, float, int, int]:
        sim = Simulator(self.fixed, self.fmu)
        try:
            r = least_squares(lambda z: joint_residuals(sim, self.data, z), z0, bounds=self.bounds, x_scale="jac",
                              max_nfev=self.max_nfev, xtol=1e-10, ftol=1e-10, diff_step=1e-4)
            return r.x, float(r.cost), int(r.nfev), sim.runs
        finally:
            sim.close()


def _polish(sim: Simulator, data: Sequence[Measurement], z0: np.ndarray, bounds: Any) -> Any:
    """The best start carried on to convergence."""
    return least_squares(lambda z: joint_residuals(sim, data, z), z0, bounds=bounds, x_scale="jac", max_nfev=120,
                         xtol=1e-12, ftol=1e-12, diff_step=1e-4)


@dataclass
class FitResult:
    values: dict[str, float]
    two_step: dict[str, float]
    std_errors: dict[str, float]
    correlation: list[list[float]]
    rms: dict[str, dict[str, float]] = field(default_factory=dict)
    seconds: float = 0.0
    fmu_runs: int = 0
    starts: list[dict[str, Any]] = field(default_factory=list)
    stages: dict[str, float] = field(default_factory=dict)  # seconds of each stage, in order

    def to_json(self, path: str | Path, fixed: dict[str, Any]) -> Path:
        doc = {
            "about": "Film constants identified by deasim fit from measured force data (seed eq. 40, then a joint "
                     "refinement of all eight constants through the FMU). 'values' uses the FMU's parameter names.",
            "values": {**{k: v for k, v in fixed.items() if k != "frame.enabled"}, **self.values},
            "fit": {"two_step": self.two_step, "standard_errors": self.std_errors,
                    "correlation": {"order": list(self.std_errors), "matrix": self.correlation},
                    "rms": self.rms, "seconds": self.seconds, "stage_seconds": self.stages, "fmu_runs": self.fmu_runs,
                    "starts": self.starts},
        }
        path = Path(path)
        path.write_text(json.dumps(doc, indent=2) + "\n")
        return path


def rms_report(sim: Simulator, film: dict[str, float], data: Sequence[Measurement]) -> dict[str, dict[str, float]]:
    out = {}
    for m in data:
        F = sim.force(m, film)
        rms = float(np.sqrt(np.mean((F - m.F) ** 2)))
        out[m.name] = {"rms_N": rms, "rms_percent_of_range": 100 * rms / float(np.ptp(m.F))}
    return out


def _seed_prony_step(sim: Simulator, ogden: dict[str, float], rh: Measurement) -> dict[str, float]:
    """The seed's step 2: the Prony constants by eq. (40) on the ramp-hold
    test, Ogden fixed."""
    head = to_z({**ogden, "prony.c1": 0.3, "prony.c2": 0.3, "prony.nu1": 1.0, "prony.nu2": 0.1})[:4]

    def resid_prony(w: np.ndarray) -> np.ndarray:
        try:
            return (sim.force(rh, from_z(np.concatenate([head, w]))) - rh.F) / np.ptp(rh.F)
        except FMUError:
            return np.full(rh.t.size, 1e3)

    w0 = to_z({**ogden, "prony.c1": 0.4, "prony.c2": 0.3, "prony.nu1": 1.0, "prony.nu2": 0.05})[4:]
    # finite-difference steps well above the solver's noise (CVODE at 1e-9)
    r2 = least_squares(resid_prony, w0, bounds=(Z_BOUNDS[0][4:], Z_BOUNDS[1][4:]), x_scale="jac", max_nfev=60,
                       diff_step=1e-4)
    return from_z(np.concatenate([head, r2.x]))


def _refine_from_starts(job: RefineJob, z_starts: list[np.ndarray], start_method: str | None) -> tuple[list, int]:
    """The joint refinement from each start, in a process pool of the
    machine's cores: the results and the number of processes."""
    import multiprocessing as mp

    workers = max(1, min(len(z_starts), mp.cpu_count() or 1))
    if workers == 1:
        return [job(z) for z in z_starts], 1
    with mp.get_context(start_method).Pool(workers) as pool:
        return pool.map(job, z_starts), workers


def _standard_errors(best: Any, keys: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    """s^2 (J^T J)^-1 in z, mapped to the constants (delta method): their
    standard errors and correlations."""
    J = best.jac
    n_res, n_par = J.shape
    s2 = 2 * best.cost / max(n_res - n_par, 1)
    try:
        cov_z = s2 * np.linalg.inv(J.T @ J)
    except np.linalg.LinAlgError:
        cov_z = np.full((n_par, n_par), np.nan)
    values = params_of(best.x)
    base = np.array([values[k] for k in keys])
    D = np.empty((n_par, n_par))
    for a in range(n_par):
        dz = np.zeros(n_par)
        dz[a] = 1e-6
        D[:, a] = (np.array([params_of(best.x + dz)[k] for k in keys]) - base) / 1e-6
    cov = D @ cov_z @ D.T
    # residuals were divided by range*sqrt(n); the fit's s2 carries that scale
    se = np.sqrt(np.maximum(np.diag(cov), 0))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    return se, corr


def fit_film(elastic: Measurement, relaxation: Measurement, validate: Sequence[Measurement] = (),
             fixed: dict[str, Any] | None = None, fmu: str | Path | None = None, starts: int = 4, seed: int = 0,
             thin_to_hz: float = 5.0, start_method: str | None = None) -> FitResult:
    """The seed's two steps, then the joint refinement; RMS errors on every file.
    The refinement's starts run in a process pool of `start_method` ("fork",
    "spawn", "forkserver"; default: the platform's)."""
    t_start = time.perf_counter()
    stages: dict[str, float] = {}
    clock = [t_start]

    def stage(name: str) -> None:
        now = time.perf_counter()
        stages[name] = now - clock[0]
        clock[0] = now

    def thin(m: Measurement) -> Measurement:
        rate = 1.0 / float(np.median(np.diff(m.t)))
        return m.thinned(int(max(1, round(rate / thin_to_hz))))

    fixed = dict(fixed or {})
    sim = Simulator(fixed, fmu)
    try:
        geom = {n: float(sim.act.parameter_value(n)) if n not in fixed else float(fixed[n])
                for n in ("film.x_ref", "film.y_ref", "film.z_ref", "film.lambda_p", "film.eps_r", "elec.R_E", "elec.R_L")}
        fit_data = [elastic, relaxation]
        thin_data = [thin(m) for m in fit_data]
        ogden = elastic_fit(elastic, geom, seed=seed)  # seed step 1: Ogden from the fast ramp as if elastic
        stage("elastic (seed step 1, closed form)")
        two_step = _seed_prony_step(sim, ogden, thin(relaxation))
        stage("relaxation (seed step 2, eq. 40)")

        # joint refinement of all eight through the FMU, on all the fit data, from
        # several starts (the seed's result and perturbations of it)
        rng = np.random.default_rng(seed)
        with_current = any(m.i is not None for m in fit_data)
        lo, hi = Z_BOUNDS
        z_two = to_z(two_step)
        if with_current:  # the electrical constants join, from their given (or default) values
            lo, hi = np.concatenate([lo, ELEC_BOUNDS[0]]), np.concatenate([hi, ELEC_BOUNDS[1]])
            z_two = np.concatenate([z_two, np.log([geom[k] for k in ELEC_KEYS])])
        z_two = np.clip(z_two, lo + 1e-9, hi - 1e-9)
        z_starts = [z_two] + [np.clip(z_two + rng.normal(0, 0.25, z_two.size), lo + 1e-9, hi - 1e-9)
                              for _ in range(starts - 1)]
        job = RefineJob(fixed, str(fmu) if fmu is not None else None, tuple(thin_data), (lo, hi))
        results, workers = _refine_from_starts(job, z_starts, start_method)
        stage(f"joint refinement, {len(z_starts)} starts on {workers} processes")
        tried = [{"start": j, "cost": r[1], "nfev": r[2]} for j, r in enumerate(results)]
        j_best = int(np.argmin([r[1] for r in results]))
        best = _polish(sim, thin_data, results[j_best][0], (lo, hi))
        stage("polish of the best start")
        values = params_of(best.x)
        keys = FILM_KEYS + (ELEC_KEYS if with_current else ())
        se, corr = _standard_errors(best, keys)
        rms = {label: rms_report(sim, film, list(fit_data) + list(validate))
               for label, film in (("two_step", two_step), ("refined", values))}
        stage("standard errors and RMS on every file")
        return FitResult(values, two_step, dict(zip(keys, map(float, se))),
                         [[float(v) for v in row] for row in corr], rms, time.perf_counter() - t_start,
                         sim.runs + sum(r[3] for r in results), tried, stages)
    finally:
        sim.close()


def fit_figures(sim_fixed: dict[str, Any], result: FitResult, data: Sequence[Measurement], folder: Path,
                fmu: str | Path | None = None) -> list[Path]:
    """Data against the refined model (and the seed's two-step) for each file."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    sim = Simulator(sim_fixed, fmu)
    paths = []
    try:
        for m in data:
            fig, ax = plt.subplots(figsize=(8, 4.5))
            ax.plot(m.t, m.F, ".", ms=2, color="0.6", label="data")
            ax.plot(m.t, sim.force(m, result.two_step), color="C1", label="seed two-step fit")
            ax.plot(m.t, sim.force(m, result.values), color="C0", label="refined fit")
            r = result.rms["refined"].get(m.name, {})
            ax.set(xlabel="time t (s)", ylabel="film force F_f (N)",
                   title=f"{m.name}: refined RMS {r.get('rms_N', float('nan')):.4f} N "
                         f"({r.get('rms_percent_of_range', float('nan')):.2f} % of range)")
            ax.legend()
            ax.grid(alpha=0.3)
            fig.tight_layout()
            p = folder / f"fit_{m.name}.png"
            fig.savefig(p, dpi=110)
            plt.close(fig)
            paths.append(p)
    finally:
        sim.close()
    return paths
