"""What an offset of the slider line would buy (issue 6's question).

The frame with the slider on a line at distance e from the crank pivot, in
Python only: the FMU and its contract put the slider on the line through the
pivot (e = 0), so these numbers are not FMU-verified.  The film's force comes
from the FMU (the default work cycle's opening, 4 kV, 0.8 mm/s); the joint
stiffnesses from the same exact linear program as `deasim design`; the
linkage (r_c, r_r, r_s0, e) from differential evolution and a polish.
With e = 0 the joint basis equals the seed's eq. (38) (checked first).

Run: .venv/bin/python examples/slider_offset_study.py
(DEASIM_EXAMPLE_MAXITER=N shortens the global search; the tests run it with 4.)"""
import math, os, time, numpy as np
from scipy.optimize import differential_evolution, minimize
from deasim import Actuator
from deasim.tools.frame_design import film_force_along_cycle, best_stiffness, stiffness_basis, REACH_MARGIN
from deasim.experiments.scenarios import MM, phase

def angles(r_c, r_r, e, x):
    d = np.hypot(x, e); phi = np.arctan2(e, x)
    cc = (d*d + r_c*r_c - r_r*r_r) / (2*d*r_c)
    th = phi + np.arccos(np.clip(cc, -1, 1))
    px, py = r_c*np.cos(th), r_c*np.sin(th)
    thr = np.arctan2(e - py, x - px)
    return np.vstack([th, th - thr, thr]), cc, x - px

def basis(r_c, r_r, r_s0, e, x, h=1e-7):
    a0, _, _ = angles(r_c, r_r, e, np.array([r_s0]))
    ap, _, _ = angles(r_c, r_r, e, x + h); am, _, _ = angles(r_c, r_r, e, x - h)
    a, cc, fwd = angles(r_c, r_r, e, x)
    return 2 * (a - a0) * (ap - am) / (2*h), cc, fwd

with Actuator() as act:
    res, t_open = film_force_along_cycle(act, 4000.0, 0.8*MM)
sel = phase(res, 0.0, t_open)
x_all, f_all = res["x"][sel], res["F_f"][sel]
inr = (x_all >= 19*MM) & (x_all <= 33*MM)
idx = np.flatnonzero(inr); idx = idx[np.unique(np.round(np.linspace(0, idx.size-1, 240)).astype(int))]
xs, ff = x_all[idx], f_all[idx]
stroke = np.linspace(14*MM, 36*MM, 200)
# sanity: e = 0 basis equals the seed's formula
B0, _, _ = basis(0.0489, 0.06, 0.0821, 0.0, xs)
print("e=0 check", np.max(np.abs(B0 - stiffness_basis(0.0489, 0.06, 0.0821, xs))) / np.max(np.abs(B0)))

def obj(z, with_e):
    r_c, r_r, s = z[:3]; e = z[3] if with_e else 0.0
    if not (0 < r_c <= 0.06 and 0 < r_r <= 0.06 and 0.01 <= s <= 0.99 and abs(e) <= 0.03):
        return 1e3
    _, cc, fwd = angles(r_c, r_r, e, stroke)
    if np.any(np.abs(cc) > 1 - 1e-6) or np.any(fwd < REACH_MARGIN):
        return 1e3
    # r_s0 within the positions where the mechanism closes: scan the closing range
    lo = max(abs(r_r - r_c), 1e-4); hi = r_r + r_c
    cand = np.linspace(lo, hi, 400)
    _, ccc, fw = angles(r_c, r_r, e, cand)
    ok = cand[(np.abs(ccc) < 1 - 1e-6) & (fw > 0)]
    if ok.size < 2: return 1e3
    r_s0 = ok[0] + s * (ok[-1] - ok[0])
    B, _, _ = basis(r_c, r_r, r_s0, e, xs)
    if not np.all(np.isfinite(B)): return 1e3
    return best_stiffness(B, ff, TARGET)[1]

TARGET = 1.55
for with_e in (True,):
    bounds = [(1e-3, 0.06), (1e-3, 0.06), (0.02, 0.98)] + ([(-0.03, 0.03)] if with_e else [])
    t = time.time()
    maxiter = int(os.environ.get("DEASIM_EXAMPLE_MAXITER", "60"))
    de = differential_evolution(obj, bounds, args=(with_e,), seed=1, maxiter=maxiter, popsize=15, tol=1e-8, polish=False, init="sobol")
    pol = minimize(obj, de.x, args=(with_e,), method="Nelder-Mead", options={"xatol": 1e-7, "fatol": 1e-7, "maxiter": 2000})
    best = min((de.fun, de.x), (pol.fun, pol.x), key=lambda p: p[0])
    z = best[1]
    print("offset" if with_e else "no offset", "band", round(best[0], 4), "r_c, r_r (mm), s, e (mm):", np.round(z * [1e3, 1e3, 1, 1e3][:len(z)], 3), round(time.time()-t,1), "s")
    r_c, r_r, s = z[:3]; e = z[3] if with_e else 0.0
    lo = max(abs(r_r - r_c), 1e-4); hi = r_r + r_c
    cand = np.linspace(lo, hi, 400); _, ccc, fw = angles(r_c, r_r, e, cand); ok = cand[(np.abs(ccc) < 1 - 1e-6) & (fw > 0)]
    r_s0 = ok[0] + s * (ok[-1] - ok[0])
    B, _, _ = basis(r_c, r_r, r_s0, e, xs); K, band = best_stiffness(B, ff, TARGET)
    F = ff + K @ B
    print("   r_s0", round(1e3*r_s0, 3), "K", np.round(K, 5), "band check", round(np.ptp(F), 4), "mean", round(np.mean(F), 4))
