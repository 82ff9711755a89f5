"""Identification of the film's QLV constants (eqs. 13-14: Ogden mu_k,
alpha_k; Prony c_i, nu_i) from lab tests, all fitted jointly through the
FMU's own C (libdeafilm), from several deterministic starts.

The fit minimises the sum over the tests of the mean square force error in
units of each test's peak force, so that every test weighs the same
whatever its length or sampling. Each test enters at its fit samples
(`fit_samples`): every sample while the grips move, and, while they hold,
samples spaced evenly in the logarithm of the time since they stopped, so
that a long hold does not outweigh its own first seconds."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from scipy.optimize import least_squares

from deasim.film.labdata import LabTest
from deasim.film.library import FilmLaw, Geometry, elastic, max_terms, run_specimen

MAX_FIT_SAMPLES = 600     # per test
HOLD_PER_DECADE = 40      # fit samples per decade of a hold
STABILITY_RANGE = (0.05, 20.0)  # stretches scanned for Drucker stability
UNDETERMINED = 1.0        # a 95 % half-width beyond this fraction of the value


@dataclass
class SpecimenTest:
    """A lab test on a specimen of known geometry."""

    data: LabTest
    geometry: Geometry

    @property
    def name(self) -> str:
        return self.data.name


def fit_samples(test: LabTest, limit: int = MAX_FIT_SAMPLES) -> np.ndarray:
    """Indices of the samples a fit uses: every sample where the grips move
    (by more than 0.1 % of their range since the last kept one), log-spaced
    ones in time while they hold, and the first and last; at most `limit`."""
    d, t = test.displacement, test.t
    span = float(np.ptp(d)) or 1.0
    keep = [0]
    last_d, hold_start, last_mark = d[0], t[0], -math.inf
    for k in range(1, t.size):
        if abs(d[k] - last_d) > 1e-3 * span:
            keep.append(k)
            last_d, hold_start, last_mark = d[k], t[k], -math.inf
            continue
        mark = math.log10(max(t[k] - hold_start, 1e-6)) * HOLD_PER_DECADE
        if mark - last_mark >= 1.0:
            keep.append(k)
            last_mark = mark
    if keep[-1] != t.size - 1:
        keep.append(t.size - 1)
    idx = np.asarray(keep)
    if idx.size > limit:  # thin evenly, keeping the ends
        idx = idx[np.unique(np.round(np.linspace(0, idx.size - 1, limit)).astype(int))]
    return idx


@dataclass
class Terms:
    """How many terms the law has, and how its constants map to the
    optimiser's unknowns: per Ogden term log|mu| and alpha (its sign fixed by
    the start), per Prony term a share u in [0, 1] (c_i = u_i prod_{j<i}
    (1 - u_j), so that sum c <= 1) and log nu."""

    ogden: int
    prony: int
    signs: tuple[int, ...]

    def law(self, x: np.ndarray) -> FilmLaw:
        p = self.ogden
        mu = tuple(s * math.exp(x[2 * k]) for k, s in enumerate(self.signs))
        alpha = tuple(float(x[2 * k + 1]) for k in range(p))
        c, left = [], 1.0
        for i in range(self.prony):
            u = float(x[2 * p + 2 * i])
            c.append(u * left)
            left *= 1.0 - u
        nu = tuple(math.exp(x[2 * p + 2 * i + 1]) for i in range(self.prony))
        return FilmLaw(mu, alpha, tuple(c), nu)

    def unknowns(self, law: FilmLaw) -> np.ndarray:
        x: list[float] = []
        for m, a in zip(law.mu, law.alpha):
            x += [math.log(abs(m)), a]
        left = 1.0
        for c, nu in zip(law.c, law.nu):
            u = c / left if left > 0 else 0.0
            x += [min(max(u, 0.0), 1.0), math.log(nu)]
            left *= 1.0 - u
        return np.asarray(x)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        lo: list[float] = []
        hi: list[float] = []
        for s in self.signs:
            lo += [math.log(1e-3), 0.05 if s > 0 else -30.0]
            hi += [math.log(1e9), 30.0 if s > 0 else -0.05]
        for _ in range(self.prony):
            lo += [0.0, math.log(1e-6)]
            hi += [1.0, math.log(1e4)]
        return np.asarray(lo), np.asarray(hi)


def _residuals(law: FilmLaw, tests: Sequence[SpecimenTest], samples: Sequence[np.ndarray]) -> np.ndarray:
    out = []
    for test, idx in zip(tests, samples):
        d = test.data
        model = run_specimen(test.geometry, law, d.t[idx], d.displacement[idx]).force
        out.append((model - d.force[idx]) / (d.peak_force * math.sqrt(idx.size)))
    return np.concatenate(out)


def starts(ogden: int, prony: int, tests: Sequence[SpecimenTest]) -> list[tuple[Terms, FilmLaw]]:
    """The deterministic starts: sign patterns and exponents of the Ogden
    terms, Prony rates spread over the time scales of the tests."""
    peak_stress = max(t.data.peak_force / t.geometry.area for t in tests)
    times = np.concatenate([t.data.t - t.data.t[0] for t in tests])
    t_short = max(float(np.min(np.diff(np.sort(np.unique(times))))) * 10, 0.05)
    t_long = max(float(times.max()) / 3.0, 10 * t_short)
    nu = tuple(float(v) for v in np.geomspace(1.0 / t_short, 1.0 / t_long, prony)) if prony else ()
    c = tuple([0.6 / max(prony, 1)] * prony)
    patterns: list[tuple[tuple[int, ...], tuple[float, ...]]] = {
        1: [((1,), (2.0,)), ((1,), (4.0,)), ((-1,), (-2.0,))],
        2: [((1, 1), (1.5, 5.0)), ((1, -1), (2.0, -2.0)), ((1, 1), (1.0, 3.0)), ((1, -1), (4.0, -1.0))],
        3: [((1, 1, -1), (1.5, 5.0, -2.0)), ((1, -1, 1), (1.0, -2.0, 6.0)), ((1, 1, 1), (0.5, 2.0, 6.0))],
    }[ogden]
    out = []
    for signs, alpha in patterns:
        # moduli that share out the peak stress at a stretch of 2
        mu = tuple(s * peak_stress / (ogden * abs(2.0 ** a - 2.0 ** (-a / 2)) or 1.0) for s, a in zip(signs, alpha))
        out.append((Terms(ogden, prony, signs), FilmLaw(mu, alpha, c, nu)))
    return out


@dataclass
class StartResult:
    law: FilmLaw
    cost: float
    nfev: int
    ok: bool


def _fit_one(terms: Terms, start: FilmLaw, tests: Sequence[SpecimenTest], samples: Sequence[np.ndarray]) -> StartResult:
    def fun(x: np.ndarray) -> np.ndarray:
        try:
            return _residuals(terms.law(x), tests, samples)
        except Exception:  # a trial law the C refuses (an overflowing power): a large, finite residual
            return np.full(sum(s.size for s in samples), 1e3)
    lo, hi = terms.bounds()
    x0 = np.clip(terms.unknowns(start), lo + 1e-12, hi - 1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        res = least_squares(fun, x0, bounds=(lo, hi), x_scale="jac", max_nfev=400 * x0.size, xtol=1e-10,
                            ftol=1e-12, gtol=1e-10)
    return StartResult(_ordered(terms.law(res.x)), float(res.cost), int(res.nfev), bool(res.success))


def _ordered(law: FilmLaw) -> FilmLaw:
    """Prony terms from the fastest to the slowest (the fit's labels are free)."""
    order = sorted(range(law.prony_terms), key=lambda i: -law.nu[i])
    return FilmLaw(law.mu, law.alpha, tuple(law.c[i] for i in order), tuple(law.nu[i] for i in order))


@dataclass
class Constant:
    name: str
    value: float
    half_width: float  # of the 95 % confidence interval
    determined: bool


@dataclass
class TestMetrics:
    test: str
    samples: int
    rms_percent_of_peak: float
    peak_error_percent: float
    loop_area_error_percent: float | None

    def as_json(self) -> dict[str, object]:
        return {"test": self.test, "rms_percent_of_peak": self.rms_percent_of_peak,
                "peak_error_percent": self.peak_error_percent,
                "loop_area_error_percent": self.loop_area_error_percent}


@dataclass
class Identification:
    law: FilmLaw
    constants: list[Constant]
    correlation: np.ndarray
    metrics: list[TestMetrics]
    starts: list[StartResult]
    stable_range: tuple[float, float]
    warnings: list[str] = field(default_factory=list)


def _loop_area(d: np.ndarray, f: np.ndarray) -> float:
    """The area of the force-displacement loop, the energy a cycle dissipates."""
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(d)))


def metrics(law: FilmLaw, test: SpecimenTest, idx: np.ndarray | None = None) -> tuple[TestMetrics, np.ndarray]:
    """A test's errors with the law, over its fit samples (all samples if
    idx is None); also the model's force at those samples."""
    d = test.data
    idx = np.arange(d.t.size) if idx is None else idx
    model = run_specimen(test.geometry, law, d.t[idx], d.displacement[idx]).force
    data = d.force[idx]
    peak = d.peak_force
    rms = float(np.sqrt(np.mean((model - data) ** 2)) / peak * 100.0)
    peak_err = float((np.max(model) - np.max(data)) / np.max(data) * 100.0)
    loop = None
    if d.has_unloading():
        a_data = _loop_area(d.displacement[idx], data)
        loop = float((_loop_area(d.displacement[idx], model) - a_data) / abs(a_data) * 100.0) if a_data else None
    return TestMetrics(test.name, int(idx.size), rms, peak_err, loop), model


def stable_range(law: FilmLaw, scan: tuple[float, float] = STABILITY_RANGE) -> tuple[float, float]:
    """The stretches around 1 over which the fitted Ogden energy is Drucker
    stable in uniaxial, equibiaxial and pure-shear (planar) deformation,
    in tension and compression: d sigma / d lambda > 0 in each (for an
    incompressible membrane, d tau : d eps > 0 reduces to that), scanned over
    `scan` as Abaqus's material evaluation does."""
    lam = np.geomspace(scan[0], scan[1], 4001)
    ok = np.ones(lam.size, dtype=bool)
    for mode in ("uniaxial", "equibiaxial", "pure-shear"):
        _, k = elastic(mode, law, lam)
        ok &= k > 0
    one = int(np.argmin(np.abs(lam - 1.0)))
    if not ok[one]:
        return (1.0, 1.0)
    lo = one
    while lo > 0 and ok[lo - 1]:
        lo -= 1
    hi = one
    while hi < lam.size - 1 and ok[hi + 1]:
        hi += 1
    return (float(lam[lo]), float(lam[hi]))


def _statistics(law: FilmLaw, tests: Sequence[SpecimenTest], samples: Sequence[np.ndarray]
                ) -> tuple[list[Constant], np.ndarray]:
    """95 % intervals and correlations of the constants from the Jacobian
    of the weighted residuals at the optimum (central differences), with the
    residual variance as the noise: linearised, and optimistic where the
    model's own error is correlated in time (docs/film-from-lab-tests.md)."""
    names = list(law.parameters())
    values = np.array(list(law.parameters().values()))

    def law_of(v: np.ndarray) -> FilmLaw:
        p = dict(zip(names, v))
        return FilmLaw.from_parameters(p)

    r0 = _residuals(law, tests, samples)
    J = np.empty((r0.size, values.size))
    for j, v in enumerate(values):
        h = 1e-5 * max(abs(v), 1e-8)
        up, down = values.copy(), values.copy()
        up[j] += h
        down[j] -= h
        J[:, j] = (_residuals(law_of(up), tests, samples) - _residuals(law_of(down), tests, samples)) / (2 * h)
    dof = max(r0.size - values.size, 1)
    s2 = float(r0 @ r0) / dof
    # scale the columns so that the normal matrix is well conditioned
    scale = np.where(np.abs(values) > 0, np.abs(values), 1.0)
    Js = J * scale
    u, sv, vt = np.linalg.svd(Js, full_matrices=False)
    tiny = sv < sv[0] * 1e-10
    inv = np.where(tiny, 0.0, 1.0 / np.where(tiny, 1.0, sv) ** 2)
    cov_s = (vt.T * inv) @ vt * s2
    cov = cov_s * np.outer(scale, scale)
    sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
    undetermined_dir = np.abs(vt[tiny]).max(axis=0) > 0.1 if tiny.any() else np.zeros(values.size, dtype=bool)
    constants = []
    for j, name in enumerate(names):
        hw = 1.96 * sd[j]
        determined = bool(not undetermined_dir[j] and hw <= UNDETERMINED * abs(values[j]))
        constants.append(Constant(name, float(values[j]), float(hw if not undetermined_dir[j] else math.inf), determined))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(sd, sd)
    corr = np.where(np.isfinite(corr), corr, 0.0)
    return constants, corr


THINNING = {"uniaxial": 0.5, "pure-shear": 1.0, "equibiaxial": 2.0}


def thickness_stretch_range(tests: Sequence[SpecimenTest]) -> tuple[float, float]:
    """The thickness stretches lambda_3 the tests reach: lambda^-b / lambda_p
    (b = 1/2 uniaxial, 1 pure shear, 2 equibiaxial). The Ogden law's
    constants are fitted there; elsewhere the law is an extrapolation."""
    lo, hi = math.inf, 0.0
    for t in tests:
        lam = 1.0 + t.data.displacement / t.geometry.gauge_length
        lam = lam[lam > 0]
        l3 = lam ** -THINNING[t.geometry.mode] / t.geometry.prestretch
        lo, hi = min(lo, float(l3.min())), max(hi, float(l3.max()))
    return lo, hi


def identify(tests: Sequence[SpecimenTest], ogden: int = 2, prony: int = 2,
             progress: Callable[[int, int], None] | None = None,
             operating_stretch: tuple[float, float] | None = None,
             operating_prestretch: float = 3.0, max_starts: int | None = None) -> Identification:
    """Fits the law with `ogden` and `prony` terms to all tests jointly.
    With the actuator's operating stretch range (pure shear at
    `operating_prestretch`), warns where the fitted law is not stable there
    or not measured there."""
    max_o, max_p = max_terms()
    if not 1 <= ogden <= max_o:
        raise ValueError(f"--ogden {ogden} is out of range: allowed range is [1, {max_o}]")
    if not 1 <= prony <= max_p:
        raise ValueError(f"--prony {prony} is out of range: allowed range is [1, {max_p}]")
    if not tests:
        raise ValueError("no test to fit")
    samples = [fit_samples(t.data) for t in tests]
    candidates = starts(ogden, prony, tests)[:max_starts]
    results: list[StartResult] = []
    for k, (terms, start) in enumerate(candidates):
        results.append(_fit_one(terms, start, tests, samples))
        if progress:
            progress(k + 1, len(candidates))
    best = min(range(len(results)), key=lambda k: (results[k].cost, k))
    law = results[best].law
    constants, corr = _statistics(law, tests, samples)
    mets = [metrics(law, t, idx)[0] for t, idx in zip(tests, samples)]
    stable = stable_range(law)
    notes = [f"{c.name} = {c.value:.6g} cannot be determined by these data (95 % interval "
             f"{'unbounded' if math.isinf(c.half_width) else f'+-{c.half_width:.3g}'})"
             for c in constants if not c.determined]
    if operating_stretch is not None:
        lo, hi = operating_stretch
        if lo < stable[0] or hi > stable[1]:
            notes.append(f"the actuator's operating stretch {lo:.3g} to {hi:.3g} leaves the range where the fitted "
                         f"Ogden energy is stable ({stable[0]:.3g} to {stable[1]:.3g})")
        t_lo, t_hi = thickness_stretch_range(tests)
        a_lo, a_hi = 1.0 / (hi * operating_prestretch), 1.0 / (lo * operating_prestretch)
        if a_lo < 0.9 * t_lo or a_hi > 1.1 * t_hi:
            notes.append(f"the actuator's film (pure shear, width prestretch {operating_prestretch:g}, stretch {lo:.3g} "
                         f"to {hi:.3g}) thins to {a_lo:.3g} to {a_hi:.3g} of its thickness; these tests reach "
                         f"{t_lo:.3g} to {t_hi:.3g} only, so the law there is an extrapolation: laws that fit these "
                         "tests equally can differ there many times over (add pure-shear or equibiaxial tests "
                         "that thin the film as far)")
    return Identification(law, constants, corr, mets, results, stable, notes)
