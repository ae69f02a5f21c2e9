"""simulate / compare: shapes, dtypes, equality with the CLI, errors."""

import numpy as np
import pytest

import mre

SUMMARY_KEYS = {
    "controller", "record", "scale", "duration_s", "dt_s", "ts_s", "peak_abs_accel_mps2",
    "rms_abs_accel_mps2", "peak_rel_disp_m", "peak_drift_m", "peak_isolator_stroke_m",
    "left_envelope", "peak_current_a", "rms_current_a", "rms_force_error_n",
    "peak_force_error_n", "solver_failures", "fallbacks", "inverse_out_of_range_steps",
    "bounds_relaxed_steps", "solver_iterations", "diverged_at_s", "wall_time_s",
    "pga_g", "current_tv_a_per_s", "coil_energy_j", "time_outside_envelope_s",
    "peak_base_shear_n", "warnings",
    # issue 12: idle current, the inverse's counters, the share of steps at a current limit
    "idle_current_a", "idle_window_peak_ground_mps2", "clamped_steps",
    "inverse_handed_off_steps", "inverse_not_finite_steps", "current_lowered_steps",
    "saturated_low_steps", "saturated_high_steps", "stroke_guard_steps", "input_not_finite_steps",
    "current_at_limit_fraction",
    # issue 20: every counter reaches the summary (one schema)
    "control_steps", "input_not_finite_steps", "zero_current_steps", "ceiling_current_steps",
    # issue 25: the stroke fail-safe
    "fail_safe_steps",
}


@pytest.fixture(scope="module")
def passive():
    return mre.simulate(mre.el_centro(), controller="passive", current_a=1.5, duration=6.0)


def test_shapes_dtypes_and_orientation(passive):
    r = passive
    n = int(round(6.0 / 1e-3)) + 1
    assert r.n_steps == n and r.n_floors == 3
    for name in ("time", "ground_accel", "current", "force_desired", "force_isolator"):
        a = getattr(r, name)
        assert a.shape == (n,) and a.dtype == np.float64, name
    for name in ("displacement", "velocity", "acceleration"):
        a = getattr(r, name)
        assert a.shape == (n, 3) and a.dtype == np.float64, name
        assert a.flags["C_CONTIGUOUS"], name
    assert r.states.shape == (n, 6)
    assert np.allclose(np.diff(r.time), 1e-3)
    # Column i is floor i + 1: the summary's per-floor peaks are the column peaks.
    assert r.summary["peak_rel_disp_m"] == list(np.abs(r.displacement).max(axis=0))
    assert r.summary["peak_abs_accel_mps2"] == list(np.abs(r.acceleration).max(axis=0))
    assert np.all(r.current == 1.5)
    assert np.all(np.isnan(r.force_desired))  # passive asks for no force
    assert np.all(np.isfinite(r.force_isolator))
    assert set(r.summary) == SUMMARY_KEYS
    assert r.controller == "passive" and r.counters["control_steps"] == (n - 1) // 5 + 1
    # A constant 1.5 A for 6 s in the default 2-ohm coil: no chattering, R·I²·t of energy.
    assert r.summary["current_tv_a_per_s"] == 0.0
    assert r.summary["coil_energy_j"] == pytest.approx(2.0 * 1.5**2 * 6.0, rel=1e-12)
    base_shear = np.abs(r.acceleration @ np.array([30.0, 30.0, 30.0])).max()
    assert r.summary["peak_base_shear_n"] == pytest.approx(base_shear, rel=1e-12)


def test_ground_accel_is_the_interpolated_record(passive):
    rec = mre.el_centro()
    assert np.array_equal(passive.ground_accel, rec.accel_at(passive.time))


def test_fixed_base_has_nan_isolator_signals():
    r = mre.simulate("elcentro", controller="fixed-base", duration=2.0)
    assert np.all(np.isnan(r.current)) and np.all(np.isnan(r.force_isolator))
    assert r.summary["peak_isolator_stroke_m"] is None
    assert r.counters["control_steps"] == 0


@pytest.mark.parametrize(
    "cli_args, kwargs",
    [
        (["--controller", "passive", "--current", "2.0", "--duration", "8"],
         dict(controller="passive", current_a=2.0, duration=8.0)),
        (["--controller", "fixed-base", "--record", "elcentro-chopra", "--scale", "0.5"],
         dict(record="elcentro-chopra", controller="fixed-base", scale=0.5)),
        (["--controller", "passive", "--ts", "0.01", "--duration", "5"],
         dict(controller="passive", ts=0.01, duration=5.0)),
    ],
)
def test_equals_the_cli(cli_run, cli_args, kwargs):
    cli_summary, ts = cli_run(*cli_args)
    r = mre.simulate(**kwargs)
    py_summary = dict(r.summary)
    cli_summary.pop("wall_time_s")
    py_summary.pop("wall_time_s")
    # summary.json prints shortest round-trip floats: equal to the last digit means equal.
    assert py_summary == cli_summary
    # Every column of timeseries.csv, to the last printed digit.
    assert np.array_equal(ts["t_s"], np.round(r.time, 6))  # times are printed with 6 decimals
    assert np.array_equal(ts["ag_mps2"], r.ground_accel)
    for i in range(3):
        assert np.array_equal(ts[f"x{i + 1}_m"], r.displacement[:, i])
        assert np.array_equal(ts[f"v{i + 1}_mps"], r.velocity[:, i])
        assert np.array_equal(ts[f"a{i + 1}_mps2"], r.acceleration[:, i])
    for col, arr in (("current_a", r.current), ("f_desired_n", r.force_desired),
                     ("f_isolator_n", r.force_isolator)):
        assert np.array_equal(ts[col], arr, equal_nan=True), col


def test_record_object_path_and_name_agree(repo_root):
    path = repo_root / "data" / "elcentro" / "RSN6_IMPVALL.I_I-ELC180-hor1.AT2"
    a = mre.simulate(mre.el_centro(), controller="passive", duration=3.0)
    b = mre.simulate(str(path), controller="passive", duration=3.0)
    c = mre.simulate(path, controller="passive", duration=3.0)
    assert np.array_equal(a.displacement, b.displacement)
    assert np.array_equal(a.displacement, c.displacement)


def test_scale_is_linear_on_the_fixed_base():
    a = mre.simulate(controller="fixed-base", duration=3.0)
    b = mre.simulate(controller="fixed-base", duration=3.0, scale=2.0)
    assert np.allclose(b.displacement, 2.0 * a.displacement, rtol=1e-12, atol=1e-18)
    assert b.summary["scale"] == 2.0


def test_config_dict_and_file_are_the_same(tmp_path):
    cfg = {"isolator": {"k0": 5.0e4}, "sim": {"ts": 0.01}, "controllers": {"passive": {"current_a": 0.5}}}
    a = mre.simulate(controller="passive", duration=3.0, config=cfg)
    p = tmp_path / "run.toml"
    p.write_text("[isolator]\nk0 = 5.0e4\n[sim]\nts = 0.01\n[controllers.passive]\ncurrent_a = 0.5\n")
    b = mre.simulate(controller="passive", duration=3.0, config=p)
    assert np.array_equal(a.displacement, b.displacement)
    assert a.summary["ts_s"] == 0.01 and np.all(a.current == 0.5)
    # A keyword setting overrides the config.
    c = mre.simulate(controller="passive", duration=3.0, config=cfg, current_a=1.0)
    assert np.all(c.current == 1.0)


def test_bad_input_raises_value_errors_with_the_rust_message(tmp_path):
    with pytest.raises(ValueError, match="known: fixed-base, mpc-nn"):
        mre.simulate(controller="no-such-controller", duration=1.0)
    with pytest.raises(ValueError, match="unknown setting `gain`"):
        mre.simulate(controller="passive", duration=1.0, gain=3.0)
    with pytest.raises(ValueError, match="current"):
        mre.simulate(controller="passive", duration=1.0, current_a=-1.0)
    with pytest.raises(ValueError, match="floor mass"):
        mre.simulate(controller="passive", duration=1.0,
                     config={"structure": {"masses": [30.0, -30.0, 30.0]}})
    with pytest.raises(ValueError, match="k9"):
        mre.simulate(controller="passive", config={"isolator": {"k9": 1.0}})
    with pytest.raises(ValueError, match="multiple"):
        mre.simulate(controller="passive", duration=1.0, ts=0.0045)
    with pytest.raises(ValueError, match="duration"):
        mre.simulate(controller="passive", duration=-1.0)
    missing = tmp_path / "missing.toml"
    with pytest.raises(OSError) as e:
        mre.simulate(controller="passive", config=missing)
    assert e.value.filename == str(missing)
    with pytest.raises(mre.MreFileError, match="nope.AT2"):
        mre.simulate(tmp_path / "nope.AT2", controller="passive")


def test_default_controller_is_mpc_nn():
    if "mpc-nn" in mre.controllers():
        r = mre.simulate(duration=1.0)
        assert r.controller == "mpc-nn"
    else:
        with pytest.raises(ValueError, match="mpc-nn.*known: fixed-base"):
            mre.simulate(duration=1.0)


def test_compare_runs_each_and_matches_simulate():
    cmp = mre.compare(duration=4.0, current_a=1.0)
    assert list(cmp) == mre.controllers()
    one = mre.simulate(controller="passive", duration=4.0, current_a=1.0).summary
    got = dict(cmp["passive"])
    got.pop("wall_time_s"), one.pop("wall_time_s")
    assert got == one
    sub = mre.compare("elcentro-chopra", ["passive", "fixed-base"], duration=2.0)
    assert list(sub) == ["passive", "fixed-base"]
    with pytest.raises(ValueError, match="nope"):
        mre.compare(controllers=["fixed-base", "nope"], duration=1.0)
