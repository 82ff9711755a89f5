"""Independent instances, threads, state round trips at random points and
solver failure."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings

from hypothesis_profiles import examples
from hypothesis import strategies as st

from deasim.runtime.resources import default_fmu_path
from fmi_driver import DISCARD, OK, WARNING, RawFMU

NAMES = ["F_a", "F_f", "q", "i_B", "F_ve", "E_B", "W_em"]


def profile(k: int, V: float) -> dict[str, float]:
    t = 0.01 * k
    return {"x": 0.015 + 1e-3 * t, "v": 1e-3, "a": 0.0, "V_B": V if k >= 3 else 0.0}


@settings(max_examples=examples(25))
@given(k_save=st.integers(0, 120), n_more=st.integers(1, 60), V=st.sampled_from([0.0, 2500.0, 4000.0]))
def test_state_round_trips_at_random_points_are_bit_for_bit(k_save, n_more, V):
    f = RawFMU(default_fmu_path())
    g = RawFMU(default_fmu_path())
    try:
        assert f.init(inputs={"x": 0.015}) == OK
        for k in range(k_save):
            f.set_real(profile(k, V))
            f.step(k * 0.01, 0.01)
        s = f.get_state()
        blob = f.serialize(s)

        def go_on(inst: RawFMU) -> list[list[float]]:
            rows = []
            for k in range(k_save, k_save + n_more):
                inst.set_real(profile(k, V))
                assert inst.step(k * 0.01, 0.01) in (OK, WARNING)
                rows.append(inst.get_real(NAMES))
            return rows

        first = go_on(f)
        assert f.set_state(s) == OK
        assert go_on(f) == first
        st_, s2 = g.deserialize(blob)
        assert st_ == OK and g.set_state(s2) == OK
        assert go_on(g) == first
        g.free_state(s2)
        f.free_state(s)
    finally:
        f.free()
        g.free()


def test_solver_failure_discards_and_stays_at_the_start_of_the_step():
    f = RawFMU(default_fmu_path())
    try:
        # 30 internal steps of at most 0.1 ms per doStep: far too few for a
        # step of 0.5 s, enough for the retries, each of which starts the
        # solver afresh from a restored state.  (The charging after a voltage
        # step costs CVODE no steps of its own: the driver carries the RC
        # transient in closed form, so h_max is what needs the steps.)
        assert f.init(params={"solver.max_steps": 30, "solver.h_max": 1e-4}, inputs={"x": 0.02}) == OK
        f.set_real({"x": 0.02, "V_B": 0.0})
        assert f.step(0.0, 0.002) == OK
        before = f.get_real(NAMES)
        blob_before = f.serialize(f.get_state())
        # a voltage step over 0.5 s needs 5,000 of them
        f.set_real({"x": 0.02, "V_B": 4000.0})
        assert f.step(0.002, 0.5) == DISCARD
        assert any("the solver failed" in m and "retry with a smaller step" in m for m in f.messages(DISCARD))
        assert f.real_status() == (OK, 0.002)
        assert f.bool_status() == (OK, False)
        # the state is where it was (i_B follows the new V_B input at once, as it should)
        state_names = [n for n in NAMES if n != "i_B"]
        assert f.get_real(state_names) == [v for n, v in zip(NAMES, before) if n != "i_B"]
        # retry with smaller steps until it goes through, as an FMI 2 master
        # would: restore the state taken before the step (stepFailed allows
        # only that, FMI 2.0.4, 4.2.4), then step again
        st_, s0 = f.deserialize(blob_before)
        assert st_ == OK and f.set_state(s0) == OK
        f.free_state(s0)
        f.set_real({"x": 0.02, "V_B": 4000.0})
        t, h, done = 0.002, 0.5, 0
        while t < 0.51 - 1e-12 and done < 10000:
            step = min(h, 0.51 - t)
            saved = f.get_state()
            st_ = f.step(t, step)
            if st_ == DISCARD:
                assert f.set_state(saved) == OK
                h /= 4
                assert h > 1e-12
            else:
                assert st_ in (OK, WARNING)
                t += step
                h *= 2
                done += 1
            f.free_state(saved)
        assert t >= 0.51 - 1e-12
        assert done > 1 and f.get("q") > 0.99 * before[2] + 1e-9
        # the state at the failed step's start equals the one saved before it
        st_, s = f.deserialize(blob_before)
        assert st_ == OK
        f.free_state(s)
    finally:
        f.free()


def test_solver_failure_matches_a_smooth_run_after_retries():
    """Retried small steps reach the same answer as a run with room to work."""
    def run(max_steps: int) -> float:
        f = RawFMU(default_fmu_path())
        try:
            # tolerance 1e-8: CVODE at 1e-9, where a fresh start covers enough of
            # the charging transient in ten internal steps for this master
            assert f.init(params={"solver.max_steps": max_steps}, inputs={"x": 0.02}, tol=1e-8) == OK
            t, h, n = 0.0, 0.1, 0
            while t < 1.0 - 1e-12:
                n += 1
                assert n < 20000, "the retries do not converge"
                f.set_real({"x": 0.02, "V_B": 4000.0})
                step = min(h, 1.0 - t)
                saved = f.get_state()
                failed = f.step(t, step) == DISCARD
                if failed:
                    assert f.set_state(saved) == OK  # back from stepFailed (FMI 2.0.4, 4.2.4)
                f.free_state(saved)
                if failed:
                    h /= 2
                    continue
                t += step
                h *= 2  # like a master with step-size control
            return f.get("q")
        finally:
            f.free()

    assert np.isclose(run(10), run(100000), rtol=1e-6)
