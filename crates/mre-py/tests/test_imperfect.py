"""Plant ≠ model, sensors, coil and faults from Python (the TOML keys as a config dict)."""

import numpy as np
import pytest

import mre


def run(config=None, **kw):
    return mre.simulate(mre.el_centro(), controller="mpc-analytic", duration=4.0,
                        config=config, **kw)


def test_zero_imperfections_are_the_nominal_run():
    a = run()
    b = run(config={"sensors": {"noise_x_m": 0.0, "delay_periods": 0},
                    "coil": {"tau_s": 0.0, "slew_a_per_s": 0.0}})
    assert np.array_equal(a.acceleration, b.acceleration)
    assert np.array_equal(a.current, b.current, equal_nan=True)


def test_plant_override_and_coil_lag_change_the_run():
    a = run()
    heavy = run(config={"plant": {"structure": {"masses": [45.0, 45.0, 45.0]}}})
    assert not np.array_equal(a.acceleration, heavy.acceleration)
    lag = run(config={"coil": {"tau_s": 0.02}})
    # A 20 ms lag smooths the current: its total variation drops.
    assert lag.summary["current_tv_a_per_s"] < a.summary["current_tv_a_per_s"]


def test_a_fault_is_reported_and_the_current_stays_in_range():
    r = run(config={"faults": [{"kind": "coil-open", "t_s": 2.0}]})
    assert np.all(r.current[r.time >= 2.0 + 5e-3] == 0.0)
    assert np.all((r.current >= 0.0) & (r.current <= 6.0))
    assert r.summary["faults"][0]["kind"] == "coil-open"


def test_bad_imperfections_name_the_key():
    with pytest.raises(mre.MreError, match="noise_x_m"):
        run(config={"sensors": {"noise_x_m": -1.0}})
    with pytest.raises(mre.MreError, match="tau_s"):
        run(config={"coil": {"tau_s": -0.01}})
