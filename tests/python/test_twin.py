"""The Python twin (scipy solve_ivp on the seed's equations written again)
agrees with the FMU."""

from __future__ import annotations


import numpy as np
import pytest

from deasim import Actuator, MotionProfile, VoltageProfile
from deasim.runtime.profiles import communication_grid
from deasim.runtime.resources import default_parameters
from deasim.experiments.scenarios import work_cycle_profiles
from deasim.experiments.twin import Twin

PARAMS = default_parameters()


@pytest.mark.parametrize("case", ["work-cycle", "jumps-unrelaxed"])
def test_twin_and_fmu_agree_to_1e6_of_range(case, fmu_path):
    p = dict(PARAMS)
    if case == "work-cycle":
        motion, volts, _ = work_cycle_profiles(2e-3)
    else:
        p["film.relaxed_at_start"] = False
        motion = MotionProfile(0.02).hold(1.0).step(0.028).ramp(0.022, 3e-3).hold(2.0)
        volts = VoltageProfile(1000.0).set(0.5, 3500.0).set(3.0, 0.0)
    grid = communication_grid(0.0, motion.end_time, 0.02, motion.breakpoints() + volts.breakpoints())
    twin = Twin(p).run(motion, volts, grid)
    with Actuator(fmu_path, params=p, tolerance=1e-10) as act:
        res = act.run(motion, volts, grid=grid)
    for name, values in twin.items():
        rng = max(float(np.ptp(res[name])), 1e-300)
        err = float(np.max(np.abs(values - res[name]))) / rng
        assert err <= 1e-6, f"{name}: twin and FMU differ by {err:.3g} of the range"
