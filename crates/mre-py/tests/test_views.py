"""pandas and matplotlib views (skipped cleanly when the package is missing), placeholders."""

import numpy as np
import pytest

import mre


@pytest.fixture(scope="module")
def result():
    return mre.simulate(controller="passive", current_a=1.0, duration=2.0)


def test_to_pandas_has_the_timeseries_columns(result):
    pd = pytest.importorskip("pandas")
    df = result.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert df.index.name == "t_s" and len(df) == result.n_steps
    assert list(df.columns) == [
        "ag_mps2", "x1_m", "x2_m", "x3_m", "v1_mps", "v2_mps", "v3_mps",
        "a1_mps2", "a2_mps2", "a3_mps2", "current_a", "f_desired_n", "f_isolator_n",
    ]
    assert np.array_equal(df["x2_m"].to_numpy(), result.displacement[:, 1])


def test_plot_headless(result, tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib

    assert matplotlib.get_backend().lower() == "agg"
    fig, axes = result.plot()
    # Ground, displacement, acceleration, current, force: current and force apart.
    assert len(axes) == 5
    for ax in axes:
        assert "(" in ax.get_ylabel() and ")" in ax.get_ylabel(), ax.get_ylabel()
        assert ax.get_legend() is not None
    assert [t.get_text() for t in axes[1].get_legend().get_texts()] == [
        "floor 1", "floor 2", "floor 3"]
    # Floors differ by colour and by line style.
    lines = axes[2].get_lines()
    assert len({ln.get_color() for ln in lines}) == 3
    assert len({str(ln.get_linestyle()) for ln in lines}) == 3
    assert axes[3].get_ylabel() == "current (A)"
    assert [t.get_text() for t in axes[4].get_legend().get_texts()] == ["produced"]
    fig.savefig(tmp_path / "run.png")
    assert (tmp_path / "run.png").stat().st_size > 1000
    fixed = mre.simulate(controller="fixed-base", duration=1.0)
    fig2, axes2 = fixed.plot(floors=[3])
    assert len(axes2) == 3
    with pytest.raises(ValueError):
        result.plot(floors=[4])
    import matplotlib.pyplot as plt

    plt.close("all")


def test_a_diverged_run_is_marked_in_plots():
    pytest.importorskip("matplotlib")
    import matplotlib.pyplot as plt

    # Six times El Centro at full current, on the nominal clamp without the stroke fail-safe
    # (the defaults of issue 25 hold even there): the stroke runs past the stop.
    nominal = {"limits": {"clamp_uncertainty": 0.0, "fail_safe_on_m": 0.0}}
    with pytest.warns(mre.DivergedWarning):
        r = mre.simulate(controller="passive", current_a=6.0, duration=20.0, scale=6.0,
                         config=nominal)
    assert r.diverged_at_s is not None
    fig, axes = r.plot()
    assert "DIVERGED" in fig._suptitle.get_text()
    for ax in axes:
        assert any(ln.get_label() == "diverged" for ln in ax.get_lines())
    cmp = mre.compare(controllers={"fixed-base": "fixed-base",
                                   "p6": {"controller": "passive", "current_a": 6.0}},
                      duration=20.0, scale=6.0, config=nominal)
    assert cmp["p6"]["diverged_at_s"] is not None
    fig2, axes2 = cmp.plot()
    assert "p6 (diverged)" in [t.get_text() for t in axes2[0].get_legend().get_texts()]
    assert cmp.plot(log=True)[1][0].get_yscale() == "log"
    assert cmp.plot(log=False)[1][0].get_yscale() == "linear"
    # on-off diverges on El Centro with the nominal clamp: its bars are a thousand times the
    # others, and the value axis goes logarithmic by itself.
    with pytest.warns(mre.DivergedWarning):
        mre.simulate(controller="on-off", duration=10.0, config=nominal)
    wild = mre.compare(controllers=["fixed-base", "passive", "on-off"], duration=10.0,
                       config=nominal)
    assert wild["on-off"]["diverged_at_s"] is not None
    assert wild.plot()[1][0].get_yscale() == "log"
    assert mre.compare(controllers=["fixed-base", "passive"], duration=10.0).plot()[1][
        0].get_yscale() == "linear"
    plt.close("all")


def test_comparison_table_and_plot(tmp_path):
    pd = pytest.importorskip("pandas")
    pytest.importorskip("matplotlib")
    cmp = mre.compare(duration=2.0)
    df = cmp.to_pandas()
    assert list(df.index) == list(cmp)
    assert df.loc["passive", "a3_peak_mps2"] == cmp["passive"]["peak_abs_accel_mps2"][2]
    assert pd.isna(df.loc["fixed-base", "stroke_peak_m"])
    fixed = cmp["fixed-base"]["peak_abs_accel_mps2"][2]
    assert df.loc["passive", "a3_peak_reduction_pct"] == pytest.approx(
        100 * (1 - cmp["passive"]["peak_abs_accel_mps2"][2] / fixed))
    # Without the fixed base there is no reference: summaries flattened instead.
    only = mre.compare(controllers=["passive"], duration=1.0)
    assert only.table is None
    assert only.to_pandas().loc["passive", "peak_abs_accel_mps2_3"] == only["passive"][
        "peak_abs_accel_mps2"][2]
    fig, axes = cmp.plot()
    assert len(axes) == 3
    for ax in axes:
        assert ax.get_ylabel().endswith(("(m/s²)", "(mm)")), ax.get_ylabel()
        assert [t.get_text() for t in ax.get_legend().get_texts()] == list(cmp)
    fig.savefig(tmp_path / "cmp.png")


def test_comparison_table_equals_the_cli(mre_sim_bin, tmp_path):
    pd = pytest.importorskip("pandas")
    import subprocess

    out = tmp_path / "cmp"
    subprocess.run([mre_sim_bin, "compare", "--only", "fixed-base,passive-0A", "--duration", "5",
                    "--no-plots", "--quiet", "--out", str(out)], check=True, capture_output=True)
    cli = pd.read_csv(out / "table.csv").set_index("name")
    py = mre.compare(controllers=["fixed-base", "passive"], duration=5.0, current_a=0.0).to_pandas()
    py = py.rename(index={"passive": "passive-0A"})
    assert list(cli.columns) == list(py.columns)
    for col in cli.columns:
        a, b = cli[col], py.loc[cli.index, col]
        if a.dtype == object or b.dtype == object or a.dtype == bool:
            def text(col_values):
                return ["" if pd.isna(x) else str(x).lower() for x in col_values]

            assert text(a) == text(b), col
        else:
            assert np.array_equal(a.to_numpy(float), b.to_numpy(float), equal_nan=True), col


def test_example_compare_script_saves_a_figure(repo_root, tmp_path):
    pytest.importorskip("pandas")
    pytest.importorskip("matplotlib")
    import subprocess
    import sys

    out = tmp_path / "fig.png"
    r = subprocess.run([sys.executable, str(repo_root / "examples" / "compare.py"),
                        "--duration", "2", "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "a3_peak_reduction_pct" in r.stdout and out.stat().st_size > 1000


def test_plot_window_and_notebook_table(result):
    pytest.importorskip("matplotlib")
    fig, axes = result.plot(tlim=(1.0, 3.0))
    assert axes[-1].get_xlim() == (1.0, 3.0)
    with pytest.raises(mre.MreError, match="tlim"):
        result.plot(tlim=(3.0, 1.0))
    page = result._repr_html_()
    assert page.startswith("<table>") and "</table>" in page
    # The table holds the summary's peaks, as printed to 3 decimals.
    for a in result.summary["peak_abs_accel_mps2"]:
        assert f"{a:.3f}" in page
    assert "<script" not in page


def test_controller_and_plant_reprs_show_their_settings():
    c = mre.Controller("passive", current_a=2.0)
    assert repr(c) == "Controller('passive', current_a=2.0)"
    assert repr(mre.Controller("lyapunov")) == "Controller('lyapunov')"
    assert repr(mre.Plant()) == "Plant(base='isolated', n_floors=3)"
    assert repr(mre.Plant(base="fixed")) == "Plant(base='fixed', n_floors=3)"
