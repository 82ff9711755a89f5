"""Independent FMI tools agree on the FMU: fmpy's validator and
fmutool are in test_fmu_package.py; here libcosim (Open Simulation Platform's
master, through libcosimpy) and fmpy run the same work cycle."""

from __future__ import annotations

import numpy as np
import pytest

from deasim import Actuator
from deasim.runtime.profiles import communication_grid, evaluation_times
from deasim.experiments.scenarios import work_cycle_profiles

libcosimpy = pytest.importorskip("libcosimpy")
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: E402
from libcosimpy.CosimManipulator import CosimManipulator  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402
from libcosimpy.CosimSlave import CosimLocalSlave  # noqa: E402


class Cosim:
    """One FMU in a libcosim execution, inputs overridden before every step."""

    def __init__(self, fmu_path, dt: float) -> None:
        log_output_level(CosimLogLevel.ERROR)
        self.ex = CosimExecution.from_step_size(step_size=int(round(dt * 1e9)))
        self.idx = self.ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path), instance_name="dea"))
        self.man = CosimManipulator.create_override()
        self.ex.add_manipulator(self.man)
        self.obs = CosimObserver.create_last_value()
        self.ex.add_observer(self.obs)
        self.vr = {v.name.decode(): v.reference for v in self.ex.slave_variables(self.idx)}

    def initial(self, name: str, value: float) -> None:
        self.ex.real_initial_value(self.idx, self.vr[name], value)

    def step(self, V: float, x: float, v: float, a: float) -> bool:
        self.man.slave_real_values(self.idx, [self.vr[n] for n in ("V_B", "x", "v", "a")], [V, x, v, a])
        return self.ex.step(1)

    def read(self, names: list[str]) -> list[float]:
        return self.obs.last_real_values(self.idx, [self.vr[n] for n in names])


def test_libcosim_and_fmpy_agree_on_the_work_cycle(fmu_path):
    dt = 0.01
    motion, volts, _ = work_cycle_profiles()
    breaks = motion.breakpoints() + volts.breakpoints()
    grid = communication_grid(0.0, motion.end_time, dt, breaks)
    assert np.allclose(np.diff(grid), dt)  # the cycle's breakpoints lie on libcosim's fixed grid
    ev = evaluation_times(grid, breaks, dt)
    with Actuator(fmu_path, tolerance=1e-6) as act:  # libcosim gives no tolerance: the FMU's default
        ref = act.run(motion, volts, dt=dt)
        names = list(act.outputs)
    cs = Cosim(fmu_path, dt)
    cs.initial("x", motion.x_start)
    rows = []
    for k in range(len(grid) - 1):
        x, v, a = motion.state(float(ev[k]))
        assert cs.step(volts.value(float(ev[k])), x, v, a)
        rows.append(cs.read(names))
    got = np.array(rows)
    worst = 0.0
    for j, n in enumerate(names):
        rng = max(float(np.ptp(ref[n])), 1e-300)
        err = float(np.max(np.abs(got[:, j] - ref[n][1:]))) / rng
        worst = max(worst, err)
        assert err <= 1e-9, f"{n}: libcosim and fmpy differ by {err:.3g} of the range"
    print(f"libcosim vs fmpy, {len(names)} outputs over {len(rows)} steps: worst {worst:.3g} of range")


def test_libcosim_on_a_refused_step(fmu_path):
    """What libcosim does when the FMU discards a step (documented in docs/platforms-and-interfaces.md)."""
    cs = Cosim(fmu_path, 0.01)
    cs.initial("x", 0.02)
    assert cs.step(0.0, 0.02, 0.0, 0.0)
    assert not cs.step(0.0, 0.5, 0.0, 0.0)  # out of the frame's reach: fmi2Discard -> the step fails
