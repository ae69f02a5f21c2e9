"""pandas and matplotlib views (skipped cleanly when the package is missing), placeholders."""

import numpy as np
import pytest

import mre


@pytest.fixture(scope="module")
def result():
    return mre.simulate(controller="passive", current=1.0, duration=2.0)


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
    assert len(axes) == 4
    fig.savefig(tmp_path / "run.png")
    assert (tmp_path / "run.png").stat().st_size > 1000
    fixed = mre.simulate(controller="fixed-base", duration=1.0)
    fig2, axes2 = fixed.plot(floors=[3])
    assert len(axes2) == 3
    with pytest.raises(ValueError):
        result.plot(floors=[4])
    import matplotlib.pyplot as plt

    plt.close("all")


def test_comparison_table_and_plot(tmp_path):
    pd = pytest.importorskip("pandas")
    pytest.importorskip("matplotlib")
    cmp = mre.compare(duration=2.0)
    df = cmp.to_pandas()
    assert list(df.index) == list(cmp)
    assert df.loc["passive", "peak_abs_accel_mps2_3"] == cmp["passive"]["peak_abs_accel_mps2"][2]
    assert pd.isna(df.loc["fixed-base", "peak_isolator_stroke_m"])
    fig, ax = cmp.plot()
    fig.savefig(tmp_path / "cmp.png")


def test_identification_and_training_say_what_is_missing():
    with pytest.raises(NotImplementedError, match="identif"):
        mre.identify("tests.csv")
    with pytest.raises(NotImplementedError, match="train"):
        mre.train_inverse("inverse.csv")
