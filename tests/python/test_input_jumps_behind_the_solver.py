"""Model Exchange: when a master applies new inputs at a communication point
after its solver has already evaluated the model past it (fmpy and fmusim
let CVODE step past and interpolate back), the solver's history over that
stretch belongs to the old inputs.  The FMU asks for a step event
(CompletedIntegratorStep's enterEventMode, FMI 2.0.4 3.2.2; FMI 3.0 3.2.1)
only when that matters to the master's error control: when the states'
deviation over the stretch exceeds a tenth of the master's error weight
rtol (|y| + nominal) in CVODE's norm (the root mean square over the
states; why a tenth: model_exchange.c).  Below it the master's solver
absorbs the change as any kink of a smooth input.

Checked here against an independent measure of that deviation: the FMU's
own derivatives integrated twice over the stretch, once with the old inputs
and once with the new ones, by scipy's Radau at a tolerance far below the
criterion's.  Where that deviation is clearly above a tenth of the weight
the FMU must ask, where it is clearly below it must not; the band in
between (a factor of 4 either way) is the estimate's own approximation
(one backward-Euler step of the deviation).  The cases span both sides: voltage steps from a
millivolt to a kilovolt, position, velocity and acceleration jumps from
rounding-sized to large, stretches of 0.1 to 10 ms, tolerances 1e-4 and
1e-6.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from deasim.runtime.resources import default_fmu_path
from fmi_driver import OK, WARNING, Driver

FMU = default_fmu_path()
START = {"V_B": 4000.0, "x": 0.025, "v": 1e-3, "a": 0.0}
T_JUMP = 0.02  # the communication point where the inputs change
THRESHOLD = 0.1  # of the master's error weight
JUMPS = [("V_B", 1e-3), ("V_B", 1.0), ("V_B", 100.0), ("V_B", 1000.0),
         ("x", 1e-12), ("x", 1e-9), ("x", 1e-6), ("v", 1e-9), ("v", 1e-6), ("v", 1e-3),
         ("a", 1e-4), ("a", 1e-1)]
STRETCHES = (1e-4, 1e-3, 1e-2)
RTOLS = (1e-4, 1e-6)


def integrate(drv: Driver, t0: float, t1: float, y0: np.ndarray, nominal: np.ndarray) -> np.ndarray:
    """The FMU's derivatives, at its inputs as they stand, from t0 to t1."""

    def f(t: float, y: np.ndarray) -> np.ndarray:
        st, dy = drv.derivatives_at(t, y)
        assert st == OK, drv.messages()[-2:]
        return dy

    sol = solve_ivp(f, (t0, t1), y0, method="Radau", rtol=1e-10, atol=1e-12 * nominal)
    assert sol.success, sol.message
    return sol.y[:, -1]


@lru_cache(maxsize=None)
def old_inputs(interface: str, stretch: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The master's solver with the old inputs: the states at the
    communication point and at the end of the stretch past it; the nominals."""
    drv = Driver(FMU, interface)
    try:
        assert drv.init(inputs=START) == OK
        _, y0 = drv.continuous_states()
        _, nominal = drv.nominals()
        y_k = integrate(drv, 0.0, T_JUMP, y0, nominal)
        return y_k, integrate(drv, T_JUMP, T_JUMP + stretch, y_k, nominal), nominal
    finally:
        drv.free()


def case(interface: str, name: str, jump: float, stretch: float, rtol: float) -> tuple[bool, float]:
    """(the FMU asked for a step event, the measured deviation in the master's norm)."""
    y_k, y_old, nominal = old_inputs(interface, stretch)
    drv = Driver(FMU, interface)
    try:
        assert drv.init(inputs=START, tol=rtol) == OK
        # the master's solver has evaluated past the point with the old inputs,
        # interpolates back, sets the new inputs there and completes the step
        assert drv.derivatives_at(T_JUMP + stretch, y_old)[0] == OK
        assert drv.set_time(T_JUMP) == OK and drv.set_states(y_k) == OK
        moved = dict(START, x=START["x"] + START["v"] * T_JUMP)  # the old trajectory there (a = 0)
        moved[name] += jump
        assert drv.set_real(moved) in (OK, WARNING)
        st, asked = drv.completed_integrator_step()
        assert st == OK
        # what restarting there gives over the same stretch
        y_new = integrate(drv, T_JUMP, T_JUMP + stretch, y_k, nominal)
        weight = rtol * (np.abs(y_k) + nominal)
        return asked, float(np.sqrt(np.mean(((y_new - y_old) / weight) ** 2)))
    finally:
        drv.free()


@pytest.mark.parametrize("interface", ["fmi2-me", "fmi3-me"])
def test_a_step_event_exactly_where_the_jump_matters_to_the_masters_error_weight(interface):
    seen = {"asked": 0, "absorbed": 0}
    for rtol in RTOLS:
        for stretch in STRETCHES:
            for name, jump in JUMPS:
                asked, deviation = case(interface, name, jump, stretch, rtol)
                print(f"{interface} rtol {rtol:g} stretch {stretch:g} s, {name} + {jump:g}: "
                      f"deviation {deviation:.3g} of the error weight, step event {asked}")
                if deviation > 4.0 * THRESHOLD:
                    assert asked, (rtol, stretch, name, jump, deviation)
                    seen["asked"] += 1
                elif deviation < THRESHOLD / 4.0:
                    assert not asked, (rtol, stretch, name, jump, deviation)
                    seen["absorbed"] += 1
    # both sides of the criterion are exercised, most cases outside the band
    assert seen["asked"] >= 20 and seen["absorbed"] >= 20, seen
    assert sum(seen.values()) >= 0.8 * len(RTOLS) * len(STRETCHES) * len(JUMPS), seen


def test_inputs_that_continue_the_trajectory_and_a_master_that_evaluates_forward_get_no_event():
    for interface in ("fmi2-me", "fmi3-me"):
        drv = Driver(FMU, interface)
        try:
            assert drv.init(inputs=START, tol=1e-6) == OK
            _, y = drv.continuous_states()
            # past the point, then the same trajectory set again there: nothing jumped
            drv.derivatives_at(T_JUMP + 0.01, y)
            drv.set_time(T_JUMP)
            drv.set_real({**START, "x": START["x"] + START["v"] * T_JUMP})
            assert drv.completed_integrator_step() == (OK, False)
            # a kilovolt more, but set before the solver evaluates past the point
            drv.set_time(2 * T_JUMP)
            drv.set_real({**START, "x": START["x"] + START["v"] * 2 * T_JUMP, "V_B": 5000.0})
            assert drv.derivatives_at(2 * T_JUMP, y)[0] == OK
            assert drv.completed_integrator_step() == (OK, False)
            # and the same kilovolt once the solver has evaluated past it
            drv.derivatives_at(2 * T_JUMP + 0.01, y)
            drv.set_time(2 * T_JUMP)
            drv.set_real({"V_B": 6000.0})
            assert drv.completed_integrator_step() == (OK, True)
        finally:
            drv.free()
