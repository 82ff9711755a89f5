"""A Python twin of the model: deasim.experiments.seed_equations integrated with
scipy's solve_ivp.  It shares no code with the FMU (another formulation of
the charge: q itself, not its deficit; the frame from pin positions; the
Prony branches as in eqs. 21-22), so it is a cross-check of the FMU as well
as the baseline of the benchmark."""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from deasim.experiments import seed_equations as eq
from deasim.runtime.profiles import MotionProfile, VoltageProfile, evaluation_times

class Twin:
    """The model integrated by scipy: the charge q itself (eq. 4) and the
    Prony branches as filters of d sigma_e / dt (eqs. 21-22), on the
    equations of deasim.experiments.seed_equations."""

    def __init__(self, p: dict[str, Any]) -> None:
        self.p = p
        self.RE, self.RL = p["elec.R_E"], p["elec.R_L"]
        self.xr = p["film.x_ref"]
        self.c = (p["prony.c1"], p["prony.c2"])
        self.nu = (p["prony.nu1"], p["prony.nu2"])

    def C(self, x: float) -> float:
        return float(eq.capacitance(x, self.p))

    def sigma_e(self, x: float) -> float:
        return float(eq.ogden_stress(eq.stretch(x, self.p), self.p))

    def rhs(self, t: float, y: np.ndarray, seg: tuple[float, float, float, float], V: float) -> np.ndarray:
        t0, x0, v0, a0 = seg
        tau = t - t0
        x = x0 + v0 * tau + 0.5 * a0 * tau * tau
        q, s1, s2 = y
        C = self.C(x)
        dq = V / self.RE - q / C * (1 / self.RE + 1 / self.RL)  # eq. (4)
        # eqs. (21)-(22): sigma_2i filters d(sigma_e)/dt; dsigma_e/dt by the chain rule
        v = v0 + a0 * tau
        dse = float(eq.ogden_stiffness(x / self.xr, self.p)) * v / self.xr
        return np.array([dq, self.c[0] * dse - self.nu[0] * s1, self.c[1] * dse - self.nu[1] * s2])

    def outputs(self, x: float, a: float, V: float, y: np.ndarray) -> dict[str, float]:
        q, s1, s2 = y
        C = self.C(x)
        se = self.sigma_e(x)
        c0 = 1 - self.c[0] - self.c[1]
        sigma = c0 * se + s1 + s2  # eqs. (20)-(21)
        F_ve = float(eq.force_from_stress(x, sigma, self.p))  # eq. (23)
        F_em = float(eq.maxwell_force(q, x, self.p))  # eq. (7)
        F_s = eq.frame_force(x, a, self.p)
        return {"q": q, "i_B": (V - q / C) / self.RE, "F_ve": F_ve, "F_em": F_em, "F_f": F_ve + F_em,
                "F_s": F_s, "F_a": F_ve + F_em + F_s, "C_DE": C}

    def run(self, motion: MotionProfile, volts: VoltageProfile, grid: np.ndarray, rtol: float = 1e-11) -> dict[str, np.ndarray]:
        """Outputs at the grid points.  Each smooth piece of the profiles
        (between breakpoints, which are on the grid) is one solve_ivp call
        (Radau) with the outputs at the grid points inside it."""
        x_init = motion.x_start
        C0 = self.C(x_init)
        se0 = self.sigma_e(x_init)
        y = np.array([C0 * volts.initial * self.RL / (self.RE + self.RL), 0.0, 0.0])  # relaxed: sigma_2i = 0
        if not self.p["film.relaxed_at_start"]:
            y[1], y[2] = self.c[0] * se0, self.c[1] * se0  # stretched the instant before: sigma = sigma_e
        out = {n: np.empty(len(grid)) for n in self.outputs(x_init, 0.0, 0.0, y)}
        for n, v in self.outputs(x_init, 0.0, volts.initial, y).items():
            out[n][0] = v
        breaks = motion.breakpoints() + volts.breakpoints()
        dt = float(np.min(np.diff(grid)))
        ev = evaluation_times(grid, breaks, dt)
        bset = set(breaks)
        is_break = np.array([float(e) in bset for e in ev])
        is_break[-1] = True
        k = 0
        x_prev = x_init
        while k < len(grid) - 1:
            t = float(grid[k])
            j = k + 1 + int(np.argmax(is_break[k + 1:]))
            x0, v0, a0 = motion.state(float(ev[k]))
            if x0 != x_prev:  # a jump of x: each branch takes c_i of the jump of sigma_e at once (eq. 15)
                dse = self.sigma_e(x0) - self.sigma_e(x_prev)
                y = y + np.array([0.0, self.c[0] * dse, self.c[1] * dse])
            V = volts.value(float(ev[k]))
            scale = np.array([self.C(x0) * max(abs(V), 1.0), abs(self.sigma_e(x0)) + 1e3, abs(self.sigma_e(x0)) + 1e3])
            t_eval = grid[k + 1:j + 1]
            sol = solve_ivp(self.rhs, (t, float(t_eval[-1])), y, method="Radau", t_eval=t_eval, args=((t, x0, v0, a0), V),
                            rtol=rtol, atol=rtol * 1e-3 * scale)
            for i, ti in enumerate(t_eval):
                tau = float(ti) - t
                row = self.outputs(x0 + v0 * tau + 0.5 * a0 * tau * tau, a0, V, sol.y[:, i])
                for n, v in row.items():
                    out[n][k + 1 + i] = v
            y = sol.y[:, -1]
            tau = float(t_eval[-1]) - t
            x_prev = x0 + v0 * tau + 0.5 * a0 * tau * tau
            k = j
        return out
