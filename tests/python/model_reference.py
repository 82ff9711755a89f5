"""The tests' side of each comparison with the FMU: deasim.experiments.seed_equations
(the one independent Python formulation of the seed's equations, written
from the paper and seed-notes, not from the C code) at the contract's
default parameters, any of them overridden per call."""

from __future__ import annotations

import numpy as np

from deasim.experiments import seed_equations as eq
from deasim.runtime.resources import default_parameters

EPS0 = eq.EPS0
PARAMS = default_parameters()


def p(name: str, overrides: dict | None = None) -> float:
    return (overrides or {}).get(name, PARAMS[name])


def params(overrides: dict | None = None) -> dict:
    return {**PARAMS, **(overrides or {})}


def capacitance(x: float, o: dict | None = None) -> float:
    return float(eq.capacitance(x, params(o)))


def sigma_e(lam: float, o: dict | None = None) -> float:
    return float(eq.ogden_stress(lam, params(o)))


def g_relax(t: np.ndarray, o: dict | None = None) -> np.ndarray:
    return eq.relaxation(t, params(o))


def force_from_stress(x: float, sigma: np.ndarray | float, o: dict | None = None) -> np.ndarray | float:
    return eq.force_from_stress(x, sigma, params(o))


def frame_energy(x: float, o: dict | None = None) -> float:
    return eq.frame_energy(x, params(o))


def frame_force_virtual_work(x: float, o: dict | None = None, h: float = 2e-6) -> float:
    return eq.frame_force_virtual_work(x, params(o), h)
