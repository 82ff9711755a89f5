"""libdeafilm through ctypes: the film specimen and the Ogden law in the C
of the FMUs (fmu_src/physics/film_specimen.c, film_qlv.c), so that the
constants identified from lab tests are those of the equations the FMU
integrates, not of a second implementation."""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np

from deasim.runtime.native import ENV_LIBRARY, FilmLibraryError, library, library_path, MODES  # noqa: F401


def max_terms() -> tuple[int, int]:
    """The largest Ogden and Prony term counts of the C law."""
    lib = library()
    return int(lib.deafilm_max_ogden_terms()), int(lib.deafilm_max_prony_terms())


@dataclass(frozen=True)
class FilmLaw:
    """The QLV law's constants (eqs. 13-14): Ogden moduli mu [Pa] and
    exponents alpha, Prony coefficients c and rates nu [1/s]."""

    mu: tuple[float, ...]
    alpha: tuple[float, ...]
    c: tuple[float, ...] = ()
    nu: tuple[float, ...] = ()

    @property
    def ogden_terms(self) -> int:
        return len(self.mu)

    @property
    def prony_terms(self) -> int:
        return len(self.c)

    def parameters(self) -> dict[str, float]:
        """The constants under the FMU's parameter names."""
        out: dict[str, float] = {}
        for k, (m, a) in enumerate(zip(self.mu, self.alpha), 1):
            out[f"ogden.mu{k}"] = float(m)
            out[f"ogden.alpha{k}"] = float(a)
        for i, (c, nu) in enumerate(zip(self.c, self.nu), 1):
            out[f"prony.c{i}"] = float(c)
            out[f"prony.nu{i}"] = float(nu)
        return out

    @classmethod
    def from_parameters(cls, values: dict[str, float]) -> "FilmLaw":
        """The law from FMU parameter names (ogden.mu1 ..., prony.c1 ...);
        an Ogden term with mu = 0 is absent, as in the FMU."""
        mu, alpha, c, nu = [], [], [], []
        k = 1
        while f"ogden.mu{k}" in values:
            if float(values[f"ogden.mu{k}"]) != 0.0:
                mu.append(float(values[f"ogden.mu{k}"]))
                alpha.append(float(values[f"ogden.alpha{k}"]))
            k += 1
        i = 1
        while f"prony.c{i}" in values:
            c.append(float(values[f"prony.c{i}"]))
            nu.append(float(values[f"prony.nu{i}"]))
            i += 1
        if not mu:
            raise ValueError("no Ogden term: the parameters need ogden.mu1 and ogden.alpha1")
        return cls(tuple(mu), tuple(alpha), tuple(c), tuple(nu))


@dataclass(frozen=True)
class Geometry:
    """A test specimen: its deformation, gauge length L0 [m], unstretched
    cross-section A0 [m^2] normal to the load, and the width prestretch of a
    pure-shear specimen."""

    mode: str
    gauge_length: float
    area: float
    prestretch: float = 1.0

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"mode = {self.mode!r} is not one of {', '.join(MODES)}")


@dataclass
class SpecimenResult:
    force: np.ndarray           # N
    nominal_stress: np.ndarray  # Pa
    slack: np.ndarray           # bool


def _arrays(law: FilmLaw) -> tuple[np.ndarray, ...]:
    def arr(v: tuple[float, ...]) -> np.ndarray:
        return np.ascontiguousarray(v if v else (0.0,), dtype=np.float64)
    return arr(law.mu), arr(law.alpha), arr(law.c), arr(law.nu)


def run_specimen(geometry: Geometry, law: FilmLaw, t: np.ndarray, displacement: np.ndarray,
                 stretch_step: float = 0.0) -> SpecimenResult:
    """The specimen's force over a test: t [s] and the grip displacement
    [m] from the gauge length, linear in time between samples; the film
    rested at the first displacement before t[0]. stretch_step: the largest
    stretch substep of the hereditary integral (0: the library's 4e-3; its
    error falls as the square of it)."""
    lib = library()
    t = np.ascontiguousarray(t, dtype=np.float64)
    d = np.ascontiguousarray(displacement, dtype=np.float64)
    if t.shape != d.shape or t.ndim != 1:
        raise ValueError(f"t and displacement must be 1-D arrays of one length (shapes {t.shape}, {d.shape})")
    n = t.size
    force, stress = np.empty(n), np.empty(n)
    slack = np.empty(n, dtype=np.uint8)
    mu, alpha, c, nu = _arrays(law)
    msg = ctypes.create_string_buffer(512)
    rc = lib.deafilm_specimen_run(MODES[geometry.mode], geometry.gauge_length, geometry.area, geometry.prestretch,
                                  float(stretch_step), law.ogden_terms, mu, alpha, law.prony_terms, c, nu, n, t, d, force, stress,
                                  slack, msg, len(msg))
    if rc != 0:
        raise FilmLibraryError(msg.value.decode(errors="replace"))
    return SpecimenResult(force, stress, slack.astype(bool))


def elastic(mode: str, law: FilmLaw, stretch: np.ndarray, prestretch: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """The elastic Cauchy stress (eq. 13) and d sigma / d lambda (eq. 17)
    at the stretches, in a deformation."""
    lib = library()
    lam = np.ascontiguousarray(stretch, dtype=np.float64)
    sigma, stiffness = np.empty(lam.size), np.empty(lam.size)
    mu, alpha, _, _ = _arrays(law)
    msg = ctypes.create_string_buffer(512)
    rc = lib.deafilm_elastic(MODES[mode], prestretch, law.ogden_terms, mu, alpha, lam.size, lam, sigma, stiffness,
                             msg, len(msg))
    if rc != 0:
        raise FilmLibraryError(msg.value.decode(errors="replace"))
    return sigma, stiffness
