"""deasim.experiments.seed_equations, the one Python formulation of the seed's equations
that the fit, the frame design, the twin and the tests use, against the FMU:
the frame's force from eq. (29)'s betas, from the energy of its pin
positions (virtual work) and from the FMU; the instantaneous film force
(eqs. 7, 13, 23 with the steady charge) against the FMU's freshly stretched
film."""

from __future__ import annotations

import numpy as np
import pytest

from deasim.experiments import seed_equations as eq
from deasim.runtime.resources import default_parameters
from fmi_driver import OK, Driver

P = default_parameters()
XS = np.linspace(0.013, 0.037, 9)


def fmu_outputs(fmu_path, x: float, V: float, params: dict, names: list[str]) -> list[float]:
    drv = Driver(fmu_path, "fmi2-cs")
    try:
        assert drv.init(params=params, inputs={"x": x, "V_B": V}) == OK
        return drv.get_real(names)
    finally:
        drv.free()


def test_the_frame_force_three_ways(fmu_path):
    by_betas = eq.frame_spring_force(XS, P)
    by_work = np.array([eq.frame_force_virtual_work(float(x), P) for x in XS])
    by_fmu = np.array([fmu_outputs(fmu_path, float(x), 0.0, {}, ["F_s"])[0] for x in XS])
    scale = float(np.max(np.abs(by_fmu)))
    assert scale > 0.5
    np.testing.assert_allclose(by_betas, by_work, rtol=0, atol=1e-7 * scale)
    np.testing.assert_allclose(by_betas, by_fmu, rtol=0, atol=1e-12 * scale)


@pytest.mark.parametrize("V", [0.0, 3000.0, 6000.0])
def test_the_instantaneous_film_force_is_the_fmus_freshly_stretched_film(fmu_path, V):
    # stretched the instant before: the whole elastic stress, the charge at steady state
    params = {"film.relaxed_at_start": False, "frame.enabled": False}
    F = eq.elastic_film_force(XS, V, P)
    got = np.array([fmu_outputs(fmu_path, float(x), V, params, ["F_f"])[0] for x in XS])
    np.testing.assert_allclose(got, F, rtol=1e-12)
    q = eq.quasi_static_charge(XS, V, P)
    got_q = np.array([fmu_outputs(fmu_path, float(x), V, params, ["q"])[0] for x in XS])
    np.testing.assert_allclose(got_q, q, rtol=1e-12, atol=1e-30)


def test_one_vacuum_permittivity():
    import deasim.tools.fit
    import deasim.tools.frame_design
    import deasim.experiments.twin

    assert eq.EPS0 == 8.8541878128e-12
    for module in (deasim.tools.fit, deasim.tools.frame_design, deasim.experiments.twin):
        assert not hasattr(module, "EPS0"), module.__name__
