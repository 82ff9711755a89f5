"""The seed's equations in Python, once: an independent formulation of the
model, written from the paper and seed-notes.md, not from the C code.

It serves the fit's first step (the elastic response of eq. 13 with the
Maxwell force of eq. 7), the frame design's fast search (the frame of eqs.
26-38 vectorised over x), the twin (deasim.experiments.twin, which integrates eq. 4 and
eqs. 21-22 with scipy) and the tests' cross-checks.  Where the FMU and this
module must agree, the tests compare them; where an independent route
exists it is used here (the frame's force from the energy of its pin
positions, by virtual work, against the FMU's eq. 38 with eq. 29's betas).

Parameters are a mapping of the contract's names (film.x_ref, ...)."""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

EPS0 = 8.8541878128e-12  # vacuum permittivity (F/m), as the contract fixes it

Params = Mapping[str, Any]
ArrayLike = float | np.ndarray


# -- the film: geometry and electrical (eqs. 1-4, 6-7) -------------------------------


def stretch(x: ArrayLike, p: Params) -> ArrayLike:
    """lambda = x / x' (eq. 1)."""
    return x / p["film.x_ref"]


def thickness(x: ArrayLike, p: Params) -> ArrayLike:
    """z = z' / (lambda lambda_p): incompressible pure shear (eq. 1)."""
    return p["film.z_ref"] / (stretch(x, p) * p["film.lambda_p"])


def capacitance(x: ArrayLike, p: Params) -> ArrayLike:
    """C = eps0 eps_r x y / z with the prestretched width y = lambda_p y' (eq. 2)."""
    eps = EPS0 * p["film.eps_r"]
    return eps * x * p["film.lambda_p"] * p["film.y_ref"] / thickness(x, p)


def divider(p: Params) -> float:
    """k = R_L / (R_E + R_L): the film's share of the source voltage at steady state (eq. 4)."""
    return p["elec.R_L"] / (p["elec.R_E"] + p["elec.R_L"])


def quasi_static_charge(x: ArrayLike, V: ArrayLike, p: Params) -> ArrayLike:
    """The charge at electrical steady state, k C(x) V (eq. 4 with dq/dt = 0)."""
    return divider(p) * capacitance(x, p) * V


def maxwell_force(q: ArrayLike, x: ArrayLike, p: Params) -> ArrayLike:
    """F_em = -q^2 / (C x) (eq. 7): the electrostatic energy's derivative at constant charge."""
    return -q * q / (capacitance(x, p) * x)


# -- the film: quasi-linear viscoelasticity (eqs. 12-23) -----------------------------


def ogden_stress(lam: ArrayLike, p: Params) -> ArrayLike:
    """sigma_e = sum_k mu_k (lambda^alpha_k - (lambda lambda_p)^-alpha_k) (eq. 13, pure shear)."""
    lp = p["film.lambda_p"]
    return sum(p[f"ogden.mu{k}"] * (lam ** p[f"ogden.alpha{k}"] - (lam * lp) ** -p[f"ogden.alpha{k}"])
               for k in (1, 2))


def ogden_stiffness(lam: ArrayLike, p: Params) -> ArrayLike:
    """d sigma_e / d lambda."""
    lp = p["film.lambda_p"]
    return sum(p[f"ogden.mu{k}"] * p[f"ogden.alpha{k}"]
               * (lam ** (p[f"ogden.alpha{k}"] - 1) + lp ** -p[f"ogden.alpha{k}"] * lam ** (-p[f"ogden.alpha{k}"] - 1))
               for k in (1, 2))


def relaxation(t: ArrayLike, p: Params) -> ArrayLike:
    """g(t) = c0 + c1 exp(-nu1 t) + c2 exp(-nu2 t), c0 = 1 - c1 - c2 (eq. 14)."""
    c1, c2 = p["prony.c1"], p["prony.c2"]
    return (1 - c1 - c2) + c1 * np.exp(-p["prony.nu1"] * t) + c2 * np.exp(-p["prony.nu2"] * t)


def force_from_stress(x: ArrayLike, sigma: ArrayLike, p: Params) -> ArrayLike:
    """F_ve = z' y' / lambda sigma (eq. 23): the Cauchy stress on the current cross-section."""
    return p["film.z_ref"] * p["film.y_ref"] / stretch(x, p) * sigma


def elastic_film_force(x: ArrayLike, V: ArrayLike, p: Params) -> ArrayLike:
    """The instantaneous response: the elastic force of eq. (13) and the
    Maxwell force of the quasi-static charge (the seed's first fitting step)."""
    return force_from_stress(x, ogden_stress(stretch(x, p), p), p) + maxwell_force(quasi_static_charge(x, V, p), x, p)


# -- the frame (eqs. 24-38) -----------------------------------------------------------


def reach(r_c: float, r_r: float) -> tuple[float, float]:
    """Slider positions the linkage reaches: the triangle closes, and with a
    crank longer than the rod the slider stays beyond the crank pin's foot
    (eq. 26's branch, xi > 0)."""
    fold = math.sqrt(r_c * r_c - r_r * r_r) if r_c > r_r else 0.0
    return max(abs(r_r - r_c), fold), r_r + r_c


def frame_kinematics(r_c: float, r_r: float, x: ArrayLike) -> tuple[np.ndarray, ...]:
    """theta_c, theta_r, beta_c = d theta_c / dx, beta_r = d theta_r / dx (eqs. 26, 29)."""
    x = np.asarray(x, dtype=float)
    cc = np.clip((x * x + r_c * r_c - r_r * r_r) / (2 * x * r_c), -1.0, 1.0)
    th_c = np.arccos(cc)
    sc = np.sin(th_c)
    th_r = np.arcsin(-r_c * sc / r_r)
    xi = np.sqrt(r_r * r_r - r_c * r_c * sc * sc)
    beta_c = 1.0 / (-r_c * r_c * sc * cc / xi - r_c * sc)
    beta_r = -r_c * cc * beta_c / xi
    return th_c, th_r, beta_c, beta_r


def joint_deflections(r_c: float, r_r: float, r_s0: float, x: ArrayLike) -> np.ndarray:
    """Rotations [th_c, th_c - th_r, th_r] from the undeflected frame at r_s0 (eqs. 31-33), 3 x n."""
    th_c, th_r, _, _ = frame_kinematics(r_c, r_r, x)
    t0c, t0r, _, _ = frame_kinematics(r_c, r_r, np.array([r_s0]))
    return np.vstack([th_c - t0c, (th_c - th_r) - (t0c - t0r), th_r - t0r])


def stiffness_basis(r_c: float, r_r: float, r_s0: float, x: ArrayLike) -> np.ndarray:
    """g_j(x) with the frame's spring force sum_j K_j g_j(x) (eq. 38, both
    halves, split by joint): linear in the stiffnesses, 3 x n."""
    _, _, beta_c, beta_r = frame_kinematics(r_c, r_r, x)
    d = joint_deflections(r_c, r_r, r_s0, x)
    return np.vstack([2 * beta_c * d[0], 2 * (beta_c - beta_r) * d[1], 2 * beta_r * d[2]])


def frame_spring_force(x: ArrayLike, p: Params) -> np.ndarray:
    """The frame's spring force of eq. (38) (eq. 29's betas)."""
    K = np.array([p["frame.K1"], p["frame.K2"], p["frame.K3"]])
    return K @ stiffness_basis(p["frame.r_c"], p["frame.r_r"], p["frame.r_s0"], np.atleast_1d(x))


def frame_energy(x: float, p: Params) -> float:
    """Energy of the joint springs of both halves from the pin positions: the
    crank pin above the slider line, the slider at (x, 0); no beta involved."""
    rc, rr, rs0 = p["frame.r_c"], p["frame.r_r"], p["frame.r_s0"]
    K = (p["frame.K1"], p["frame.K2"], p["frame.K3"])

    def joint_angles(rs: float) -> tuple[float, float, float]:
        th_c = math.acos((rs * rs + rc * rc - rr * rr) / (2 * rs * rc))
        px, py = rc * math.cos(th_c), rc * math.sin(th_c)
        th_r = math.atan2(-py, rs - px)  # the rod's direction from the crank pin to the slider
        return th_c, th_c - th_r, th_r

    a, a0 = joint_angles(x), joint_angles(rs0)
    return 2 * 0.5 * sum(k * (u - u0) ** 2 for k, u, u0 in zip(K, a, a0))


def frame_force_virtual_work(x: float, p: Params, h: float = 2e-6) -> float:
    """dU/dx of frame_energy by a fourth-order central difference: the
    spring force by virtual work, independent of eq. (29)."""
    f = frame_energy
    return (-f(x + 2 * h, p) + 8 * f(x + h, p) - 8 * f(x - h, p) + f(x - 2 * h, p)) / (12 * h)


def frame_force(x: float, a: float, p: Params) -> float:
    """The whole frame force of eq. (38): springs (by virtual work) plus the
    inertia and weight of the moving mass, (m_s + m_eq)(a + g) (eq. 30)."""
    if not p["frame.enabled"]:
        return 0.0
    return frame_force_virtual_work(x, p, h=1e-7) + (p["frame.m_s"] + p["film.m_eq"]) * (a + p["g"])
