"""Design of the compliant frame for a constant thrust (seed: the frame is
sized "on the basis of the proposed simulations") and dimensioning of its
spring hinges by eq. (39).

The film's force along the work cycle's opening comes from the FMU (the
platform position is imposed, so the film's force does not depend on the
frame).  The frame's force is linear in the joint stiffnesses for a fixed
linkage (eq. 38): F_s(x) = sum_j K_j g_j(x) + (m_s + m_eq)(a + g).  So for a
given linkage (r_c, r_r, r_s0) the stiffnesses that make the thrust flattest
(smallest max - min over the range, or smallest worst deviation from a target)
are the solution of a small linear program, found exactly; a global search
(scipy's differential evolution) runs over the three lengths only, then a
local polish.  The chosen frame is finally re-simulated through the FMU and
the band reported from that run."""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import differential_evolution, linprog, minimize

from deasim.experiments import seed_equations as eq
from deasim.runtime.actuator import Actuator, ParamSource, Result, load_parameters
from deasim.experiments.scenarios import MM, band_over, phase, work_cycle_profiles

REACH_MARGIN = 0.5 * MM  # keep the stroke this far inside the linkage's reach (beta -> inf at its ends)
K_MAX = 2.0  # N.m/rad, upper bound of a joint stiffness in the search

# -- the frame in numpy (eqs. 26-38), vectorised over x: deasim.experiments.seed_equations ---

frame_kinematics = eq.frame_kinematics
joint_deflections = eq.joint_deflections
stiffness_basis = eq.stiffness_basis
reach = eq.reach


def reaches(r_c: float, r_r: float, x_lo: float, x_hi: float, margin: float = REACH_MARGIN) -> bool:
    lo, hi = reach(r_c, r_r)
    return lo + margin <= x_lo and x_hi <= hi - margin


# -- the inner linear program -----------------------------------------------------


# a joint whose stiffness is below this fraction of the stiffest joint's adds
# nothing the others cannot: it is built as a plain pivot (K = 0), and the
# others are solved again without it
NEGLIGIBLE_STIFFNESS = 1e-3


def best_stiffness(basis: np.ndarray, f_film: np.ndarray, target: float | None,
                   min_thrust: float | None = None, pivots: tuple[bool, bool, bool] = (False, False, False)
                   ) -> tuple[np.ndarray, float]:
    """Stiffnesses K >= 0 (<= K_MAX) minimising max(F) - min(F) of
    F = f_film + K . basis (with F >= min_thrust if given: say 0 for an
    actuator that keeps pulling), or max |F - target|; joints marked in
    `pivots` are plain pivots (K = 0).  Returns (K, objective)."""
    k_bounds = [(0.0, 0.0) if p else (0.0, K_MAX) for p in pivots]
    n = f_film.size
    if target is None:
        # variables K1, K2, K3, L, U: minimise U - L, L <= F_i <= U
        c = np.array([0, 0, 0, -1.0, 1.0])
        A = np.vstack([np.column_stack([basis.T, np.zeros(n), -np.ones(n)]),     # F_i - U <= 0
                       np.column_stack([-basis.T, np.ones(n), np.zeros(n)])])   # L - F_i <= 0
        b = np.concatenate([-f_film, f_film])
        bounds = k_bounds + [(min_thrust, None), (None, None)]
    else:
        # variables K1, K2, K3, e: minimise e, |F_i - target| <= e
        c = np.array([0, 0, 0, 1.0])
        A = np.vstack([np.column_stack([basis.T, -np.ones(n)]),
                       np.column_stack([-basis.T, -np.ones(n)])])
        b = np.concatenate([target - f_film, f_film - target])
        bounds = k_bounds + [(0, None)]
    res = linprog(c, A_ub=A, b_ub=b, bounds=bounds, method="highs")
    if not res.success:
        return np.zeros(3), math.inf
    return res.x[:3], float(res.fun)


# -- spring hinges, eq. (39) --------------------------------------------------------

# preferred diameters of spring-steel wire (EN 10270-1), mm
STANDARD_WIRE_MM = (0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50, 0.55, 0.60, 0.65, 0.70, 0.75, 0.80, 0.90, 1.00,
                    1.10, 1.20, 1.25, 1.40, 1.50, 1.60, 1.80, 2.00, 2.20, 2.50, 2.80, 3.00)


def helical_hinge_stiffness(E: float, nu: float, d: float, D: float, l: float) -> float:
    """Bending stiffness of one close-wound helical spring, seed eq. (39)
    as written: k = 0.95 E/(2 + nu) r^5/(R l), r = d/2, R = (D - d)/2 (N.m/rad).
    (A textbook energy estimate gives about half this value: seed-notes.)"""
    r, R = d / 2, (D - d) / 2
    return 0.95 * E / (2 + nu) * r**5 / (R * l)


def coil_length_for(k: float, E: float, nu: float, d: float, D: float) -> float:
    """Coil length l that gives the stiffness k by eq. (39)."""
    r, R = d / 2, (D - d) / 2
    return 0.95 * E / (2 + nu) * r**5 / (R * k)


def bending_stress(k: float, theta: float, d: float, D: float) -> float:
    """Largest bending stress in the wire of one spring turned by theta: moment
    M = k theta on the wire section, 32 M / (pi d^3), times the curvature
    factor of a coiled wire (4C^2 - C - 1) / (4C (C - 1)), C = D_mean / d."""
    C = (D - d) / d
    curvature = (4 * C * C - C - 1) / (4 * C * (C - 1))
    return curvature * 32 * k * abs(theta) / (math.pi * d**3)


@dataclass
class Hinge:
    joint: str
    K: float                  # joint stiffness (N.m/rad), two springs
    theta_max: float          # largest rotation over the stroke (rad)
    wire_d_mm: float | None = None
    outer_D_mm: float | None = None
    coil_length_mm: float | None = None
    coils: float | None = None
    spring_k: float | None = None
    stress_MPa: float | None = None
    ok: bool = False
    reason: str = ""

    def as_dict(self) -> dict[str, Any]:
        return {k: (float(v) if isinstance(v, np.floating) else v) for k, v in self.__dict__.items()}


def dimension_hinge(joint: str, K: float, theta_max: float, E: float = 206e9, nu: float = 0.3,
                    allowable: float = 1000e6, index_range: tuple[float, float] = (4.0, 12.0),
                    max_coil_length: float = 0.030) -> Hinge:
    """Two close-wound springs per joint (K = 2 k, eq. 39): over the standard
    wire sizes and spring indices C = D_mean/d in index_range, the coil
    length that gives k = K/2 must be at least 3 coils and at most
    max_coil_length; of those, the thinnest wire (then the lowest stress)
    whose bending stress at theta_max stays within the allowable value."""
    h = Hinge(joint, K, theta_max)
    if K <= 0.0:
        h.ok, h.reason = True, "no spring needed (K = 0): a plain pivot"
        return h
    k = K / 2
    fitting = []  # (d, D, l, C, stress) whose coil length is buildable
    for d_mm in STANDARD_WIRE_MM:
        d = d_mm * 1e-3
        for C in np.arange(index_range[0], index_range[1] + 1e-9, 0.5):
            D = d * (C + 1)  # outer diameter: mean diameter C d plus the wire
            l = coil_length_for(k, E, nu, d, D)
            if 3 * d <= l <= max_coil_length:
                fitting.append((d_mm, D, l, float(C), bending_stress(k, theta_max, d, D)))
    good = [c for c in fitting if c[4] <= allowable]
    if good:
        d_mm, D, l, C, stress = min(good, key=lambda c: (c[0], c[4]))
        d = d_mm * 1e-3
        h.wire_d_mm, h.outer_D_mm, h.coil_length_mm = d_mm, 1e3 * D, 1e3 * l
        h.coils, h.spring_k, h.stress_MPa, h.ok = l / d, helical_hinge_stiffness(E, nu, d, D, l), stress / 1e6, True
        h.reason = f"spring index {C:g}, stress {stress / 1e6:.0f} MPa of {allowable / 1e6:.0f} MPa allowed"
    elif fitting:
        d_mm, D, l, C, stress = min(fitting, key=lambda c: c[4])
        h.reason = (f"the bending stress at {math.degrees(theta_max):.0f} deg exceeds {allowable / 1e6:.0f} MPa for every "
                    f"standard wire whose coil fits (least: {stress / 1e6:.0f} MPa with d = {d_mm} mm, index {C:g}, "
                    f"coil {1e3 * l:.1f} mm): the joint turns too far for its stiffness")
    else:
        h.reason = (f"no standard wire gives k = {k:.4g} N.m/rad with a coil between 3 coils and "
                    f"{1e3 * max_coil_length:.0f} mm")
    return h


# -- the design ----------------------------------------------------------------------


@dataclass
class Design:
    values: dict[str, float]
    band_N: float
    mean_N: float
    min_N: float
    max_N: float
    search_band_N: float
    hinges: list[Hinge]
    seconds: float
    evaluations: int
    settings: dict[str, Any] = field(default_factory=dict)
    verification: Result | None = None

    def to_json(self, path: str | Path, film_params: dict[str, Any]) -> Path:
        doc = {
            "about": "Compliant frame designed by deasim for a flat available thrust; 'values' has the FMU's "
                     "parameter names (the film's constants used are included), 'hinges' the spring hinges "
                     "of each joint (two close-wound springs, seed eq. 39).",
            "values": {**film_params, **self.values, "frame.enabled": True},
            "hinges": {h.joint: h.as_dict() for h in self.hinges},
            "design": {"band_N": self.band_N, "band_percent_of_F_ref": 100 * self.band_N / self.settings["F_ref_N"],
                       "mean_percent_of_F_ref": 100 * self.mean_N / self.settings["F_ref_N"],
                       "mean_N": self.mean_N, "min_N": self.min_N, "max_N": self.max_N,
                       "search_band_N": self.search_band_N, "seconds": self.seconds,
                       "evaluations": self.evaluations, **self.settings},
        }
        path = Path(path)
        path.write_text(json.dumps(doc, indent=2) + "\n")
        return path


def film_force_along_cycle(act: Actuator, voltage: float, v_max: float) -> tuple[Result, float]:
    """The work cycle with the frame disabled: the film's force and the motion."""
    motion, volts, t_open = work_cycle_profiles(v_max, voltage)
    with act.overridden({"frame.enabled": False}):
        res = act.run(motion, volts, dt=min(0.01, 0.02 * MM / v_max))
    return res, t_open


def _check_request(state: str, x_range: tuple[float, float], stroke: tuple[float, float], max_link: float) -> None:
    if state not in ("on", "off"):
        raise ValueError(f"state = {state!r}: allowed values are 'on' and 'off'")
    if not (0 < x_range[0] < x_range[1]):
        raise ValueError(f"range = {x_range} m: needs 0 < x_min < x_max")
    if not (stroke[0] <= x_range[0] and x_range[1] <= stroke[1]):
        raise ValueError(f"range {x_range} m must lie within the work cycle's stroke {stroke} m")
    if not max_link > 0:
        raise ValueError(f"max link = {max_link} m is out of range: allowed range is (0, inf)")


def _film_samples(film_params: dict[str, Any], fmu: str | Path | None, voltage: float, v_max: float, state: str,
                  x_range: tuple[float, float], n_points: int) -> tuple[np.ndarray, np.ndarray, float]:
    """The positions over x_range where the frame is fitted, the force it
    must balance there (the film's, with the moving mass's inertia and
    weight) and the film's mean force over the range."""
    with Actuator(fmu, params=film_params) as act:
        res, t_open = film_force_along_cycle(act, voltage, v_max)
        m_s = float(act.parameter_value("frame.m_s")) + float(act.parameter_value("film.m_eq"))
        g = float(act.parameter_value("g"))
    sel = phase(res, 0.0, t_open) if state == "on" else phase(res, t_open, res["time"][-1])
    x_all, f_all, a_all = res["x"][sel], res["F_f"][sel], res["a"][sel]
    inr = (x_all >= x_range[0]) & (x_all <= x_range[1])
    idx = np.flatnonzero(inr)
    idx = idx[np.unique(np.round(np.linspace(0, idx.size - 1, min(n_points, idx.size))).astype(int))]
    return x_all[idx], f_all[idx] + m_s * (a_all[idx] + g), float(np.mean(f_all[inr]))


@dataclass
class _LinkageSearch:
    """The linkage (r_c, r_r and r_s0 as a fraction s of the reach) that
    the search varies, with the flattest thrust's stiffnesses at each."""

    xs: np.ndarray
    f_film: np.ndarray
    stroke: tuple[float, float]
    max_link: float
    target: float | None
    min_thrust: float | None
    evals: int = 0

    def geometry(self, z: np.ndarray) -> tuple[float, float, float] | None:
        r_c, r_r, s = z
        if not (0 < r_c <= self.max_link and 0 < r_r <= self.max_link and 0.01 <= s <= 0.99):
            return None
        if not reaches(r_c, r_r, self.stroke[0], self.stroke[1]):
            return None
        lo, hi = reach(r_c, r_r)
        return r_c, r_r, lo + s * (hi - lo)

    def objective(self, z: np.ndarray) -> float:
        self.evals += 1
        geo = self.geometry(z)
        if geo is None:  # out of bounds or of reach: a penalty that grows with the violation
            r_c, r_r, s = z
            lo, hi = reach(abs(r_c), abs(r_r))
            viol = (max(0.0, lo + REACH_MARGIN - self.stroke[0]) + max(0.0, self.stroke[1] - (hi - REACH_MARGIN))
                    + max(0.0, r_c - self.max_link) + max(0.0, r_r - self.max_link) + max(0.0, -r_c)
                    + max(0.0, -r_r) + max(0.0, 0.01 - s) + max(0.0, s - 0.99))
            return 1e3 + 1e5 * viol
        basis = stiffness_basis(*geo, self.xs)
        if not np.all(np.isfinite(basis)):
            return 1e3
        _, obj = best_stiffness(basis, self.f_film, self.target, self.min_thrust)
        return obj

    def stiffnesses(self, geo: tuple[float, float, float]) -> tuple[np.ndarray, float]:
        """The joints' stiffnesses at the linkage found: none negative, and
        a negligible one a plain pivot (the others fitted again without it)."""
        basis = stiffness_basis(*geo, self.xs)
        K, obj = best_stiffness(basis, self.f_film, self.target, self.min_thrust)
        K = np.maximum(K, 0.0)
        pivots = tuple(bool(k <= NEGLIGIBLE_STIFFNESS * float(np.max(K))) for k in K)
        if any(pivots) and not all(pivots):
            K, obj = best_stiffness(basis, self.f_film, self.target, self.min_thrust, pivots)  # type: ignore[arg-type]
            K = np.where(pivots, 0.0, np.maximum(K, 0.0))
        return K, obj


def design_frame(params: ParamSource = None, voltage: float = 6000.0, x_range: tuple[float, float] = (19 * MM, 33 * MM),
                 v_max: float = 0.8 * MM, state: str = "on", target: float | None = None, max_link: float = 0.060,
                 stroke: tuple[float, float] = (14 * MM, 36 * MM), seed: int = 1, maxiter: int = 60,
                 fmu: str | Path | None = None, E: float = 206e9, nu: float = 0.3, allowable: float = 1000e6,
                 n_points: int = 240, min_thrust: float | None = None) -> Design:
    """Finds r_c, r_r, r_s0, K1, K2, K3 for the flattest F_a over x_range in the
    chosen state ("on": the opening under voltage, "off": the closing at 0 V)."""
    _check_request(state, x_range, stroke, max_link)
    t_start = time.perf_counter()
    film_params = load_parameters(params)
    xs, f_film, f_ref = _film_samples(film_params, fmu, voltage, v_max, state, x_range, n_points)
    search = _LinkageSearch(xs, f_film, stroke, max_link, target, min_thrust)
    bounds = [(1e-3, max_link), (1e-3, max_link), (0.02, 0.98)]
    de = differential_evolution(search.objective, bounds, seed=seed, maxiter=maxiter, popsize=15, tol=1e-8,
                                polish=False, init="sobol")
    pol = minimize(search.objective, de.x, method="Nelder-Mead",
                   options={"xatol": 1e-7, "fatol": 1e-7, "maxiter": 2000})
    geo = search.geometry(pol.x if pol.fun <= de.fun else de.x)
    if geo is None:
        raise RuntimeError("the search found no linkage that reaches the whole stroke")
    r_c, r_r, r_s0 = geo
    K, search_obj = search.stiffnesses(geo)
    values = {"frame.r_c": r_c, "frame.r_r": r_r, "frame.r_s0": r_s0,
              "frame.K1": float(K[0]), "frame.K2": float(K[1]), "frame.K3": float(K[2])}

    # the whole actuator with this frame, through the FMU
    verification = simulate_with_frame(film_params, values, voltage, v_max, fmu)
    mean, lo_f, hi_f = thrust_band(verification, state, x_range)
    theta = np.max(np.abs(joint_deflections(r_c, r_r, r_s0, np.linspace(stroke[0], stroke[1], 400))), axis=1)
    hinges = [dimension_hinge(name, float(k), float(t), E=E, nu=nu, allowable=allowable)
              for name, k, t in zip(("K1 crank-ground", "K2 crank-rod", "K3 rod-slider"), K, theta)]
    settings = {"voltage_V": voltage, "x_range_mm": [1e3 * x_range[0], 1e3 * x_range[1]], "v_max_mm_s": 1e3 * v_max,
                "state": state, "target_N": target, "min_thrust_N": min_thrust, "max_link_mm": 1e3 * max_link,
                "objective": "band" if target is None else "max |F_a - target|", "search_objective_N": search_obj,
                "F_ref_N": f_ref, "plain_pivots": [j + 1 for j, k in enumerate(K) if k == 0.0]}
    values = {k: float(v) for k, v in values.items()}
    return Design(values, hi_f - lo_f, mean, lo_f, hi_f, search_obj, hinges,
                  time.perf_counter() - t_start, search.evals, settings, verification)


def simulate_with_frame(film_params: dict[str, Any], frame_values: dict[str, float], voltage: float, v_max: float,
                        fmu: str | Path | None = None) -> Result:
    motion, volts, t_open = work_cycle_profiles(v_max, voltage)
    with Actuator(fmu, params={**film_params, **frame_values, "frame.enabled": True}) as act:
        res = act.run(motion, volts, dt=min(0.01, 0.02 * MM / v_max))
    res.meta["t_open"] = t_open
    return res


def thrust_band(res: Result, state: str, x_range: tuple[float, float]) -> tuple[float, float, float]:
    t_open = res.meta["t_open"]
    sel = phase(res, 0.0, t_open) if state == "on" else phase(res, t_open, res["time"][-1])
    return band_over(res["x"][sel], res["F_a"][sel], *x_range)


def band_against_speed(film_params: dict[str, Any], frame_values: dict[str, float], voltage: float,
                       x_range: tuple[float, float], state: str, speeds_mm_s: tuple[float, ...] = (0.2, 0.4, 0.8, 1.6, 3.2, 6.4),
                       fmu: str | Path | None = None) -> list[tuple[float, float, float]]:
    """(speed mm/s, band N, mean N) of the designed frame at other peak speeds."""
    out = []
    for s in speeds_mm_s:
        res = simulate_with_frame(film_params, frame_values, voltage, s * MM, fmu)
        mean, lo, hi = thrust_band(res, state, x_range)
        out.append((s, hi - lo, mean))
    return out
