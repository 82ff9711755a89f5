"""Independent formulations of the seed's equations, written from the paper
(and seed-notes) without looking at the C code: closed forms and the frame's
geometry from pin positions.  Used by the tests as the other side of each
comparison."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
from deasim.resources import default_parameters

EPS0 = 8.8541878128e-12
PARAMS = default_parameters()


def p(name: str, overrides: dict | None = None) -> float:
    return (overrides or {}).get(name, PARAMS[name])


def capacitance(x: float, o: dict | None = None) -> float:
    eps = EPS0 * p("film.eps_r", o)
    y_p = p("film.lambda_p", o) * p("film.y_ref", o)
    return eps * y_p * p("film.lambda_p", o) * x * x / (p("film.z_ref", o) * p("film.x_ref", o))


def sigma_e(lam: float, o: dict | None = None) -> float:
    lp = p("film.lambda_p", o)
    return sum(p(f"ogden.mu{k}", o) * (lam ** p(f"ogden.alpha{k}", o) - (lam * lp) ** -p(f"ogden.alpha{k}", o))
               for k in (1, 2))


def g_relax(t: np.ndarray, o: dict | None = None) -> np.ndarray:
    c1, c2 = p("prony.c1", o), p("prony.c2", o)
    return (1 - c1 - c2) + c1 * np.exp(-p("prony.nu1", o) * t) + c2 * np.exp(-p("prony.nu2", o) * t)


def force_from_stress(x: float, sigma: np.ndarray | float, o: dict | None = None) -> np.ndarray | float:
    lam = x / p("film.x_ref", o)
    return p("film.z_ref", o) * p("film.y_ref", o) / lam * sigma


def frame_energy(x: float, o: dict | None = None) -> float:
    """Joint-spring energy of both slider-cranks from the pin positions."""
    rc, rr, rs0 = p("frame.r_c", o), p("frame.r_r", o), p("frame.r_s0", o)
    K = [p("frame.K1", o), p("frame.K2", o), p("frame.K3", o)]

    def joint_angles(rs: float) -> list[float]:
        # crank pin above the slider line, slider at (rs, 0)
        th_c = math.acos((rs * rs + rc * rc - rr * rr) / (2 * rs * rc))
        px, py = rc * math.cos(th_c), rc * math.sin(th_c)
        th_r = math.atan2(0.0 - py, rs - px)  # direction of the rod from crank pin to slider
        return [th_c, th_c - th_r, th_r]

    a, a0 = joint_angles(x), joint_angles(rs0)
    return 2 * 0.5 * sum(k * (u - u0) ** 2 for k, u, u0 in zip(K, a, a0))


def frame_force_virtual_work(x: float, o: dict | None = None, h: float = 2e-6) -> float:
    """dU/dx by a fourth-order central difference."""
    f = frame_energy
    return (-f(x + 2 * h, o) + 8 * f(x + h, o) - 8 * f(x - h, o) + f(x - 2 * h, o)) / (12 * h)
