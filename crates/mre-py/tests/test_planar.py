"""Planar runs from Python (issue 24 item 5): `mre.simulate_planar` is the Rust loop of
`mre-sim run --planar` (the same summary and time series, to the last printed digit), it
reduces to the 1-D `simulate` without eccentricity under one component, and its result's
labelled signals, DataFrame, views and plot hold together."""

import numpy as np
import pytest

import mre


@pytest.mark.parametrize(
    "cli_args, kwargs",
    [
        (["--controller", "sliding-mode", "--record", "elcentro-pair", "--pga", "0.2",
          "--duration", "6"],
         dict(record="elcentro-pair", controller="sliding-mode", pga_g=0.2, duration=6.0)),
        (["--controller", "lyapunov", "--tie-pads", "--record", "pacoima-pair", "--scale",
          "0.5", "--duration", "4"],
         dict(record="pacoima-pair", controller="lyapunov", tie_pads=True, scale=0.5,
              duration=4.0)),
        (["--controller", "passive", "--current", "1,2.5", "--record", "sylmar-pair",
          "--swap", "--duration", "3", "--ts", "0.01"],
         dict(record="sylmar-pair", controller="passive", currents=[1.0, 2.5], swap=True,
              duration=3.0, ts=0.01)),
        (["--controller", "fixed-base", "--record", "elcentro-pair", "--duration", "3"],
         dict(record="elcentro-pair", controller="fixed-base", duration=3.0)),
    ],
)
def test_equals_the_cli(cli_run, cli_args, kwargs):
    cli_summary, ts = cli_run("--planar", *cli_args)
    r = mre.simulate_planar(**kwargs)
    py_summary = dict(r.summary)
    cli_summary.pop("wall_time_s")
    py_summary.pop("wall_time_s")
    # summary.json prints shortest round-trip floats: equal to the last digit means equal.
    assert py_summary == cli_summary
    assert np.array_equal(ts["t_s"], np.round(r.time, 6))  # times printed with 6 decimals
    df = r.to_pandas()
    assert list(df.columns) == list(ts.dtype.names[1:])
    for col in df.columns:
        assert np.array_equal(ts[col], df[col].to_numpy()), col
    if r.summary["pads"]:
        assert r.clamped_steps == [p["clamped_steps"] for p in r.summary["pads"]]
    assert r.control_steps == r.summary["control_steps"]


@pytest.mark.parametrize("controller", ["sliding-mode", "mpc-analytic"])
@pytest.mark.parametrize("tie_pads", [False, True])
def test_without_eccentricity_one_component_is_the_unidirectional_run(controller, tie_pads):
    # ELC180 along x only, e = 0: both pads see the 1-D isolator's motion, so the planar
    # peaks are the 1-D ones to rounding (as the Rust test, through Python).
    p = mre.simulate_planar("elcentro", controller=controller, tie_pads=tie_pads,
                            eccentricity=(0.0, 0.0), duration=15.0)
    one = mre.simulate("elcentro", controller=controller, duration=15.0)
    assert p.summary["peak_theta_rad"] == 0.0
    assert np.all(p.theta == 0.0) and np.all(p.y == 0.0)
    np.testing.assert_allclose(p.summary["x"]["peak_abs_accel_per_floor_mps2"],
                               one.summary["peak_abs_accel_mps2"], rtol=1e-7)
    np.testing.assert_allclose(p.summary["x"]["peak_stroke_m"],
                               one.summary["peak_isolator_stroke_m"], rtol=1e-7)
    # Row by row: the MPCs' QP stops at its tolerance, so rounding differences of the state
    # become current differences of ~1e-6 A and accelerations ~1e-8 m/s² apart.
    np.testing.assert_allclose(p.accel_x, one.acceleration, rtol=1e-6, atol=1e-7)
    for pad in (0, 1):
        assert np.max(np.abs(p.current[:, pad] - one.current)) < 1e-5


def test_signals_are_labelled_and_consistent():
    r = mre.simulate_planar(controller="sliding-mode", pga_g=0.3, duration=5.0)
    n, f = r.n_steps, r.n_floors
    assert (r.x.shape, r.theta.shape, r.corner_accel.shape) == ((n, f), (n, f), (n, f))
    assert r.current.shape == (n, 2) and r.stroke.shape == (n, 2)
    assert r.ground_accel.shape == (n, 2)
    # Summary peaks from the arrays (an independent reduction of the same numbers).
    assert r.summary["peak_theta_rad"] == pytest.approx(np.abs(r.theta).max(), rel=1e-12)
    assert r.summary["peak_corner_accel_mps2"] == pytest.approx(r.corner_accel.max(), rel=1e-12)
    assert r.summary["x"]["peak_abs_accel_mps2"] == pytest.approx(
        np.abs(r.accel_x).max(), rel=1e-12)
    for p in (0, 1):
        assert r.summary["pads"][p]["peak_current_a"] == pytest.approx(
            r.current[:, p].max(), rel=1e-12)
        assert r.summary["pads"][p]["peak_stroke_m"] == pytest.approx(
            r.stroke[:, p].max(), rel=1e-12)
    # The corner acceleration bounds the centre's (a corner is the centre plus the twist).
    centre = np.hypot(r.accel_x, r.accel_y)
    assert np.all(r.corner_accel >= centre - 1e-9)
    assert np.array_equal(r.signal("theta3_rad"), r.theta[:, 2])
    assert np.array_equal(r.signal("current2_a"), r.current[:, 1])
    with pytest.raises(mre.MreError, match="unknown signal 'nope'"):
        r.signal("nope")
    # The pads differ: the eccentric cabinet twists, so its two pads see different strokes.
    assert np.abs(r.stroke[:, 0] - r.stroke[:, 1]).max() > 1e-5


def test_swap_exchanges_the_components():
    a = mre.simulate_planar("corralitos-pair", controller="fixed-base", duration=3.0)
    b = mre.simulate_planar("corralitos-pair", controller="fixed-base", duration=3.0,
                            swap=True)
    assert np.array_equal(a.ground_accel[:, ::-1], b.ground_accel)
    assert b.summary["components"] == a.summary["components"][::-1]


def test_a_pair_of_records_as_data_is_the_named_pair():
    x, y = mre.load_record("elcentro"), mre.load_record("elcentro-270")
    a = mre.simulate_planar((x, y), controller="passive", currents=2.0, duration=3.0)
    b = mre.simulate_planar("elcentro-pair", controller="passive", currents=2.0, duration=3.0)
    assert np.array_equal(a.displacement, b.displacement)
    assert a.summary["currents_a"] == [2.0, 2.0]


def test_views_and_plot():
    r = mre.simulate_planar(controller="lyapunov", duration=3.0)
    text = repr(r)
    assert text.startswith("PlanarResult(controller='lyapunov'") and len(text) < 250
    html = r._repr_html_()
    assert "peak θ (mrad)" in html and "<svg" in html and "pad 2" in html
    fig, axes = r.plot(tlim=(0.5, 2.5))
    labels = [ax.get_ylabel() for ax in axes]
    assert any("yaw" in lab for lab in labels) and any("pad current" in lab for lab in labels)
    assert [line.get_label() for line in axes[3].get_lines()] == ["pad 1", "pad 2"]
    import matplotlib.pyplot as plt

    plt.close(fig)
    fixed = mre.simulate_planar(controller="fixed-base", duration=1.0)
    fig, axes = fixed.plot()
    assert len(axes) == 3
    plt.close(fig)
