"""Your own controller in the Rust loop: `simulate(controller=obj)`."""

import sys

import numpy as np
import pytest

import mre


class ConstantCurrent:
    """A passive controller written in Python."""

    def __init__(self, current):
        self.current = current
        self.calls = 0
        self.resets = 0

    def step(self, t, state, ground_accel):
        self.calls += 1
        assert state.shape == (6,)
        return self.current

    def reset(self):
        self.resets += 1


def test_a_python_controller_matches_the_built_in_one_bit_for_bit():
    mine = ConstantCurrent(1.5)
    a = mre.simulate(mre.el_centro(), controller=mine, duration=5.0)
    b = mre.simulate(mre.el_centro(), controller="passive", current_a=1.5, duration=5.0)
    for name in ("displacement", "velocity", "acceleration", "current", "force_isolator"):
        assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), name
    assert a.counters == b.counters
    assert a.controller == "ConstantCurrent"
    assert mine.calls == b.counters["control_steps"] and mine.resets == 1
    for k in ("peak_abs_accel_mps2", "rms_abs_accel_mps2", "coil_energy_j"):
        assert a.summary[k] == b.summary[k], k


class Skyhook:
    """A simple law on the state: stiffen when floor 1 moves away from the centre."""

    name = "skyhook-ish"

    def step(self, t, state, ground_accel):
        x1, v1 = state[0], state[3]
        return 1e9 if x1 * v1 > 0 else float("nan")


def test_the_safety_clamp_and_fallbacks_apply_to_python_controllers():
    r = mre.simulate(mre.el_centro(), controller=Skyhook(), duration=4.0)
    assert r.controller == "skyhook-ish"
    i_max = 6.0
    assert np.nanmax(r.current) <= i_max
    assert r.counters["clamped_steps"] > 0 and r.counters["fallbacks"] > 0
    assert r.counters["clamped_steps"] + r.counters["fallbacks"] == r.counters["control_steps"]


def test_exceptions_propagate_and_objects_without_step_are_refused():
    class Broken:
        def step(self, t, state, ground_accel):
            if t > 0.5:
                raise RuntimeError("sensor unplugged")
            return 0.0

    with pytest.raises(RuntimeError, match="sensor unplugged"):
        mre.simulate(mre.el_centro(), controller=Broken(), duration=2.0)
    with pytest.raises(TypeError, match="step"):
        mre.simulate(mre.el_centro(), controller=object(), duration=1.0)


def test_results_say_what_ran():
    r = mre.simulate(mre.el_centro().scaled(0.5), controller="passive", duration=2.0)
    assert r.summary["record"] == "elcentro x0.5"
    assert r.summary["pga_g"] == pytest.approx(0.5 * 0.2808, abs=1e-4)
    p = mre.el_centro().scaled_to_pga(0.3)
    assert p.name == "elcentro @0.3g"
    r = mre.simulate(p, controller="passive", duration=2.0)
    assert r.summary["pga_g"] == pytest.approx(0.3, rel=1e-12)
    assert "elcentro @0.3g" in repr(r)
    with pytest.raises(mre.MreError, match="positive"):
        mre.el_centro().scaled_to_pga(-1.0)
    with pytest.warns(RuntimeWarning, match="longer than the record"):
        mre.simulate("sylmar-090", controller="passive", duration=1000.0)


# The nominal clamp without the stroke fail-safe (issue 25 made the defaults hold): on-off
# then pumps the isolator into the 50 mm stop on El Centro.
NOMINAL_CLAMP = {"limits": {"clamp_uncertainty": 0.0, "fail_safe_on_m": 0.0}}


def test_a_diverged_run_warns_and_shows_in_repr():
    with pytest.warns(mre.DivergedWarning, match="diverged"):
        r = mre.simulate(mre.el_centro(), controller="on-off", duration=5.0,
                         config=NOMINAL_CLAMP)
    assert r.diverged_at_s is not None and "DIVERGED" in repr(r)


def test_an_exception_stops_the_run_at_its_step_and_names_the_time():
    # Issue 21, class 13: the run stops at the failing step (no further calls, no remaining
    # steps at 0 A) and the exception is raised with the time and step named.
    calls = []

    class Broken:
        def step(self, t, state, ground_accel):
            calls.append(t)
            if t > 0.4999:
                raise RuntimeError("sensor unplugged")
            return 0.0

    with pytest.raises(RuntimeError, match="sensor unplugged") as info:
        mre.simulate(mre.el_centro(), controller=Broken(), duration=30.0)
    # ts = 5 ms: steps 0 … 100, the last one failing at t = 0.5 s.
    assert len(calls) == 101 and abs(calls[-1] - 0.5) < 1e-9, (len(calls), calls[-1])
    if sys.version_info >= (3, 11):
        notes = getattr(info.value, "__notes__", [])
        assert any("Broken" in n and "t = 0.5000 s" in n and "control step 100" in n
                   for n in notes), notes


def test_a_bad_return_value_is_a_type_error_at_its_step():
    class Words:
        def step(self, t, state, ground_accel):
            return "two amps"

    with pytest.raises(TypeError, match=r"step\(\) result must be a number"):
        mre.simulate(controller=Words(), duration=1.0)
