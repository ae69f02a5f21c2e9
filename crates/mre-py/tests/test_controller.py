"""Controllers stepped from Python, and a Python loop over the RK4 plant that reproduces the
Rust closed loop exactly."""

import numpy as np
import pytest

import mre


def python_closed_loop(controller, record, duration, dt=1e-3, ts=5e-3):
    """The simulator's loop written with mre.Plant and mre.Controller: RK4 at dt, the
    controller every ts with its current held, ground acceleration interpolated."""
    plant = mre.Plant()
    ratio = int(round(ts / dt))
    n = int(np.floor(duration / dt + 1e-9))
    state = np.zeros(6)
    xs = np.empty((n + 1, 3))
    acc = np.empty((n + 1, 3))
    cur = np.empty(n + 1)
    fdes = np.full(n + 1, np.nan)
    current, force = 0.0, None
    controller.reset()
    for k in range(n + 1):
        t = k * dt
        ag = record.accel_at(t)
        if k % ratio == 0:
            current, force, _ = controller.step(state, ag, t=t)
        xs[k] = state[:3]
        if force is not None:
            fdes[k] = force
        acc[k] = plant.absolute_accel(state, ag, current)
        cur[k] = current
        if k < n:
            triplet = [record.accel_at(t), record.accel_at(t + 0.5 * dt), record.accel_at(t + dt)]
            state = plant.step(state, dt, triplet, current)
    return xs, acc, cur, fdes


@pytest.mark.parametrize("current", [0.0, 3.0])
def test_python_loop_matches_the_rust_closed_loop(current):
    rec = mre.el_centro()
    ctl = mre.Controller("passive", current_a=current)
    xs, acc, cur, _ = python_closed_loop(ctl, rec, duration=3.0)
    r = mre.simulate(rec, controller="passive", current_a=current, duration=3.0)
    # Same arithmetic in the same order: bit-for-bit equal.
    assert np.array_equal(xs, r.displacement)
    assert np.array_equal(acc, r.acceleration)
    assert np.array_equal(cur, r.current)


@pytest.mark.parametrize("name", [n for n in mre.controllers() if n not in ("fixed-base", "passive")])
def test_every_registered_controller_stepped_from_python_matches(name):
    rec = mre.el_centro()
    r = mre.simulate(rec, controller=name, duration=2.0)
    xs, acc, cur, fdes = python_closed_loop(mre.Controller(name), rec, duration=2.0)
    n = r.n_steps  # a diverged run stops early; compare what it ran
    assert np.array_equal(xs[:n], r.displacement)
    assert np.array_equal(cur[:n], r.current)
    assert np.array_equal(fdes[:n], r.force_desired, equal_nan=True)


def test_step_returns_current_force_and_info():
    ctl = mre.Controller("passive", current_a=6.0)
    i, f, info = ctl.step([0.0] * 6, 0.5)
    assert i == 6.0 and f is None
    assert info["clamped"] is False and info["input_not_finite"] is False
    assert info["status"] == "NotApplicable" and info["fallback"] == "None"
    # At a large stroke the safety clamp lowers the current to the isolator's safe current.
    x1 = 4e-3
    i, _, info = ctl.step(np.array([x1, 0, 0, 0, 0, 0]), 0.0)
    assert info["clamped"] is True
    assert i == pytest.approx(mre.Isolator().safe_current(x1)) and i < 6.0
    assert ctl.name == "passive"


def test_non_finite_measurement_gives_the_safe_command():
    ctl = mre.Controller("passive", current_a=2.0)
    i, f, info = ctl.step([np.nan, 0, 0, 0, 0, 0], 0.0)
    assert i == 0.0 and info["input_not_finite"] is True


def test_bad_controller_input():
    with pytest.raises(ValueError, match="6 entries"):
        mre.Controller("passive").step([0.0] * 5, 0.0)
    # A str is the wrong type (issue 21, class 13): a TypeError naming `state`.
    with pytest.raises(TypeError, match="state must be 6 numbers"):
        mre.Controller("passive").step("abc", 0.0)
    with pytest.raises(ValueError, match="plant, not a controller"):
        mre.Controller("fixed-base")
    with pytest.raises(ValueError, match="known: fixed-base, mpc-nn"):
        mre.Controller("mpc-nonexistent")
    with pytest.raises(ValueError, match="unknown setting"):
        mre.Controller("passive", gain=1.0)


def test_plant_matches_the_isolator_force():
    plant = mre.Plant()
    iso = mre.Isolator()
    s = np.array([2e-3, 3e-3, 4e-3, 0.05, 0.0, 0.0])
    f = plant.isolator_force(s, 1.0)
    # MRE force plus saturated rolling resistance μ·W·tanh(v/v_ε) (DESIGN §2).
    btu = 0.01 * 90.0 * mre.G * np.tanh(0.05 / 1e-3)
    assert f == pytest.approx(iso.force(2e-3, 0.05, 1.0) + btu, rel=1e-12)
    fixed = mre.Plant(base="fixed")
    assert fixed.isolator_force(s, 1.0) == 0.0
    with pytest.raises(ValueError, match="dt"):
        plant.step(s, -1e-3, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="base"):
        mre.Plant(base="floating")
