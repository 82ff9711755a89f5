"""Co-simulation of two FMUs: ConstantForceDEA_Load driven by LoadSpringDamper,
a second FMU on the same core (F = F0 - k (x - x0) - c v on the platform),
coupled by a master at a fixed communication step h, against the same load
built into the load FMU (no coupling at all).

Two masters:
- fmpy (here, on deasim's FMU wrapper): at each communication point the
  spring gets the platform's x and v and its force, available at once
  (direct feedthrough), is the actuator's F_ext over the step: the force
  is held for h, a first-order coupling error;
- libcosim (Open Simulation Platform, through libcosimpy, the `cosim`
  extra): its fixed-step algorithm steps both FMUs from the values
  exchanged at the last point, so the force reaches the actuator one step
  later still.

Explicit force-position coupling around a stiff mechanical load is where
co-simulation loses accuracy and stability: the error is measured against
the built-in load at each step size."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from deasim.runtime.actuator import Result
from deasim.runtime.fmu import CoSimInstance
from deasim.runtime.load import LoadActuator
from deasim.runtime.profiles import VoltageProfile
from deasim.runtime.resources import LOAD_MODEL, SPRING_MODEL, fmu_path
from deasim.experiments.scenario_base import MM, ScenarioOutput


@dataclass
class CouplingCase:
    """The load (spring, free length, damper, constant force) and the voltage."""

    k: float = 40.0
    x0: float = 33 * MM
    c: float = 0.5
    F0: float = 0.0
    x_start: float = 20 * MM
    voltage: VoltageProfile = field(default_factory=lambda: VoltageProfile(0.0).set(0.1, 6000.0).set(0.6, 0.0))
    t_end: float = 1.0

    def builtin(self) -> dict[str, float]:
        return {"load.k": self.k, "load.x0": self.x0, "load.c": self.c, "load.F0": self.F0, "x_start": self.x_start}

    def spring(self) -> dict[str, float]:
        return {"k": self.k, "x0": self.x0, "c": self.c, "F0": self.F0}


def builtin_run(case: CouplingCase, h: float, tolerance: float = 1e-9,
                load_fmu: str | Path | None = None) -> dict[str, np.ndarray]:
    """The reference: the load inside the load FMU, sampled every h."""
    with LoadActuator(load_fmu, tolerance=tolerance, **case.builtin()) as act:
        r = act.run(case.t_end, voltage=case.voltage, dt=h, outputs=["x", "v", "F_load"])
    return {"time": r["time"], "x": r["x"], "v": r["v"], "F": r["F_load"]}


def fmpy_master(case: CouplingCase, h: float, tolerance: float = 1e-9, load_fmu: str | Path | None = None,
                spring_fmu: str | Path | None = None) -> dict[str, np.ndarray]:
    """Gauss-Seidel with the spring's direct feedthrough: F(x_k, v_k) held over [t_k, t_k + h]."""
    dea = CoSimInstance(fmu_path(load_fmu, LOAD_MODEL), "dea")
    spring = CoSimInstance(fmu_path(spring_fmu, SPRING_MODEL), "spring")
    try:
        n = int(round(case.t_end / h))
        dea.initialize(tolerance, 0.0, {"x_start": case.x_start}, {"V_B": case.voltage.initial, "F_ext": 0.0})
        spring.initialize(tolerance, 0.0, case.spring(), {"x": case.x_start, "v": 0.0})
        set_dea, get_dea = dea.reals_setter(("V_B", "F_ext")), dea.reals_getter(("x", "v"))
        set_spring, get_spring = spring.reals_setter(("x", "v")), spring.reals_getter(("F",))
        out = {k: np.empty(n + 1) for k in ("time", "x", "v", "F")}
        x, v = get_dea()
        for k in range(n + 1):
            t = k * h
            set_spring((x, v))
            F = float(get_spring()[0])
            out["time"][k], out["x"][k], out["v"][k], out["F"][k] = t, x, v, F
            if k == n:
                break
            set_dea((case.voltage.value(t), F))
            dea.do_step(t, h)
            spring.do_step(t, h)
            x, v = get_dea()
        return out
    finally:
        dea.free()
        spring.free()


def libcosim_available() -> bool:
    import importlib.util

    return importlib.util.find_spec("libcosimpy") is not None


def libcosim_master(case: CouplingCase, h: float, load_fmu: str | Path | None = None,
                    spring_fmu: str | Path | None = None) -> dict[str, np.ndarray]:
    """libcosim's fixed-step master, the FMUs connected x, v -> spring, F -> F_ext;
    V_B set before each step by a manipulator (libcosim gives no tolerance: the FMUs' default, 1e-6)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_step_size(step_size=int(round(h * 1e9)))
    dea = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path(load_fmu, LOAD_MODEL)), instance_name="dea"))
    spr = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path(spring_fmu, SPRING_MODEL)), instance_name="spring"))
    vr_d = {v.name.decode(): v.reference for v in ex.slave_variables(dea)}
    vr_s = {v.name.decode(): v.reference for v in ex.slave_variables(spr)}
    for name, value in case.spring().items():
        ex.real_initial_value(spr, vr_s[name], value)
    ex.real_initial_value(dea, vr_d["x_start"], case.x_start)
    ex.real_initial_value(spr, vr_s["x"], case.x_start)
    ex.real_initial_value(dea, vr_d["V_B"], case.voltage.initial)
    ex.connect_real_variables(dea, vr_d["x"], spr, vr_s["x"])
    ex.connect_real_variables(dea, vr_d["v"], spr, vr_s["v"])
    ex.connect_real_variables(spr, vr_s["F"], dea, vr_d["F_ext"])
    man = CosimManipulator.create_override()
    ex.add_manipulator(man)
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    n = int(round(case.t_end / h))
    out = {k: np.empty(n + 1) for k in ("time", "x", "v", "F")}
    for k in range(n + 1):
        t = k * h
        if k > 0:
            x, v = obs.last_real_values(dea, [vr_d["x"], vr_d["v"]])
            (F,) = obs.last_real_values(spr, [vr_s["F"]])
        else:
            x, v, F = case.x_start, 0.0, case.k * (case.x0 - case.x_start) + case.F0
        out["time"][k], out["x"][k], out["v"][k], out["F"][k] = t, x, v, F
        if k == n:
            break
        man.slave_real_values(dea, [vr_d["V_B"]], [case.voltage.value(t)])
        if not ex.step(1):
            raise RuntimeError(f"libcosim: the step from t = {t:g} s failed")
    return out


def coupling_errors(ref: dict[str, np.ndarray], run: dict[str, np.ndarray], stroke: float) -> dict[str, float]:
    """Worst difference of x (as a fraction of the stroke) and of the force
    (as a fraction of its range) at the run's communication points."""
    idx = np.searchsorted(ref["time"], run["time"] - 1e-9)
    return {"x": float(np.max(np.abs(run["x"] - ref["x"][idx]))) / stroke,
            "F": float(np.max(np.abs(run["F"] - ref["F"][idx]))) / float(np.ptp(ref["F"]))}


def cosim(act: Any = None, steps: tuple[float, ...] = (1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2),
          case: CouplingCase | None = None, progress: bool = False) -> ScenarioOutput:
    """The coupling study: every step size in both masters against the
    built-in load (sampled at 0.1 ms)."""
    case = case or CouplingCase()
    ref = builtin_run(case, 1e-4)
    stroke = float(np.ptp(ref["x"]))
    runs: dict[str, dict[str, np.ndarray]] = {}
    table: dict[str, dict[str, Any]] = {}
    with_libcosim = libcosim_available()
    for h in steps:
        row: dict[str, Any] = {}
        r = fmpy_master(case, h)
        runs[f"fmpy {h:g}"] = r
        row["fmpy"] = coupling_errors(ref, r, stroke)
        if with_libcosim:
            r = libcosim_master(case, h)
            runs[f"libcosim {h:g}"] = r
            row["libcosim"] = coupling_errors(ref, r, stroke)
        table[f"{h:g}"] = row
    runs["built-in"] = ref
    summary = {"load": case.spring(), "stroke_mm": stroke / MM, "errors": table,
               "libcosim": "run" if with_libcosim else "not installed (pip install deasim[cosim])"}
    return ScenarioOutput("cosim", {k: as_result(v) for k, v in runs.items()}, summary)


def as_result(series: dict[str, np.ndarray]) -> Result:
    names = ["time", "x", "v", "F"]
    data = np.rec.fromarrays([series[n] for n in names], names=names)
    return Result(np.asarray(data), {"time": "s", "x": "m", "v": "m/s", "F": "N"})
