"""`mre.sweep` (issue 16 §4): one tidy row per run, the indices of the Rust suite, the same
table serially, on threads and on a Dask cluster."""

import contextlib

import numpy as np
import pytest

import mre

pd = pytest.importorskip("pandas")

SMALL = dict(records=["elcentro", "corralitos-000"], levels=[0.1, 0.2],
             controllers=["fixed-base", "passive"], duration=2.0)


@pytest.fixture(scope="module")
def serial():
    return mre.sweep(**SMALL, threads=1)


def test_one_row_per_run_in_nested_order(serial):
    assert len(serial) == 2 * 2 * 2
    assert list(serial["record"]) == ["elcentro"] * 4 + ["corralitos-000"] * 4
    assert list(serial["level_g"]) == [0.1, 0.1, 0.2, 0.2] * 2
    assert list(serial["configuration"]) == ["fixed-base", "passive"] * 4
    assert list(serial.columns[:7]) == ["record", "level_g", "configuration", "controller",
                                        "sample", "scale", "pga_g"]
    cols = [c for c in serial.columns if c.startswith("J")]
    assert cols[0] == "J1_peak_accel_mps2" and cols[-1] == "J12_diverged" and len(cols) == 12
    assert set(mre.index_definitions()) == set(cols)
    # Each record is scaled to the level asked for.
    assert np.allclose(serial["pga_g"], serial["level_g"])


def test_indices_are_the_run_summary(serial):
    r = mre.simulate("corralitos-000", controller="passive", duration=2.0,
                     scale=float(serial["scale"].iloc[7]))
    row = serial.iloc[7]
    assert row["J1_peak_accel_mps2"] == max(r.summary["peak_abs_accel_mps2"])
    assert row["J4_peak_stroke_mm"] == pytest.approx(1e3 * r.summary["peak_isolator_stroke_m"])
    assert row["J7_peak_current_a"] == r.summary["peak_current_a"]
    fixed = serial.iloc[6]
    assert fixed["J4_peak_stroke_mm"] == 0.0 and fixed["J7_peak_current_a"] == 0.0
    assert (serial["J12_diverged"] == 0).all() and serial["diverged_at_s"].isna().all()


def test_threads_give_the_same_table(serial):
    threaded = mre.sweep(**SMALL, threads=4)
    pd.testing.assert_frame_equal(threaded, serial)
    assert threaded.to_csv(index=False) == serial.to_csv(index=False)


def test_the_suite_csv_indices_match(mre_sim_bin, tmp_path, serial):
    """The same runs through `mre-sim suite`: the index values of suite.csv."""
    import subprocess

    subprocess.run([mre_sim_bin, "suite", "--records", "elcentro", "--levels", "0.1",
                    "--controllers", "mpc-nn", "--duration", "2", "--quiet", "--no-plots",
                    "--out", str(tmp_path)], check=True, capture_output=True)
    suite = pd.read_csv(tmp_path / "suite.csv")
    row = suite[suite["configuration"] == "mpc-nn"].iloc[0]
    ours = mre.sweep(records=["elcentro"], levels=[0.1], controllers=["mpc-nn"],
                     duration=2.0, threads=1).iloc[0]
    for c in mre.index_definitions():
        assert ours[c] == pytest.approx(row[c], rel=1e-12, abs=1e-12), c


def test_variants_settings_samples_and_traces():
    df = mre.sweep(records=[mre.el_centro().truncated(2.0)], controllers=[],
                   variants={"p3": {"controller": "passive", "current_a": 3.0},
                             "mpc": {"controller": "mpc-nn"}},
                   samples=2, keep_traces=True, threads=2,
                   config={"sensors": {"noise_x_m": 1e-4, "noise_v_mps": 1e-3}})
    assert list(df["configuration"]) == ["p3", "p3", "mpc", "mpc"]
    assert list(df["controller"]) == ["passive", "passive", "mpc-nn", "mpc-nn"]
    assert list(df["sample"]) == [0, 1, 0, 1]
    assert df["level_g"].isna().all() and (df["scale"] == 1.0).all()
    # A constant current: J7 is that current, and sensor noise changes nothing.
    assert list(df["J7_peak_current_a"].iloc[:2]) == [3.0, 3.0]
    assert df["J1_peak_accel_mps2"].iloc[0] == df["J1_peak_accel_mps2"].iloc[1]
    # The MPC reads the sensors: another noise seed, another run.
    assert df["J8_rms_current_a"].iloc[2] != df["J8_rms_current_a"].iloc[3]
    res = df["result"].iloc[0]
    assert isinstance(res, mre.SimulationResult) and res.controller == "p3"
    assert np.all(res.current == 3.0)
    assert df["result"].iloc[3].summary["controller"] == "mpc-nn"


def test_progress_bar_is_optional(capsys):
    pytest.importorskip("tqdm")
    df = mre.sweep(records=["elcentro"], controllers=["passive"], duration=0.5, progress=True)
    assert len(df) == 1
    assert "mre.sweep" in capsys.readouterr().err


def test_without_tqdm_progress_shows_nothing(monkeypatch, capsys):
    import sys

    monkeypatch.setitem(sys.modules, "tqdm", None)  # import tqdm now raises ImportError
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    df = mre.sweep(records=["elcentro"], controllers=["passive"], duration=0.5, progress=True)
    assert len(df) == 1
    assert capsys.readouterr().err == ""


def test_a_bad_run_names_itself():
    with pytest.raises(mre.MreError, match="run `passive on elcentro at -0.1 g`"):
        mre.sweep(records=["elcentro"], levels=[-0.1], controllers=["passive"], duration=0.5)


@contextlib.contextmanager
def _local_dask():
    """A two-process local Dask cluster and its client."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=40) as cluster:
        with distributed.Client(cluster) as client:
            yield cluster, client


@pytest.mark.slow
def test_local_dask_cluster_gives_the_same_table(serial):
    with _local_dask() as (cluster, client):
        df = mre.sweep(**SMALL, client=client)
        df2 = mre.sweep(**SMALL, client=client, batch_size=3)
        # The runs went to the workers: the scheduler saw the batch tasks.
        assert "run_batch" in cluster.scheduler.task_prefixes
    pd.testing.assert_frame_equal(df, serial)
    pd.testing.assert_frame_equal(df2, serial)
    assert df.to_csv(index=False).encode() == serial.to_csv(index=False).encode()


# A constant current and the clairvoyant J2 schedule (stopped by its iteration budget, so
# the same on any machine) on a short record.
BOUND = dict(records=["elcentro"], levels=[0.3], duration=1.0,
             variants={"passive-3A": {"controller": "passive", "current_a": 3.0},
                       "limit-j2": {"bound": {"objective": "j2", "max_iter": 5,
                                              "max_time_s": 300.0}}})


@pytest.fixture(scope="module")
def bound_serial():
    return mre.sweep(**BOUND, threads=1)


def test_a_bound_job_is_the_bound_of_its_record_and_level(bound_serial):
    df = bound_serial
    assert list(df["configuration"]) == ["passive-3A", "limit-j2"]
    assert list(df["controller"]) == ["passive", "clairvoyant-j2"]
    j1, j2 = [c for c in df.columns if c.startswith("J")][:2]
    b = mre.bound("elcentro", objective="j2", duration=1.0, max_iter=5, max_time_s=300.0,
                  scale=float(df["scale"].iloc[1]))
    row = df.iloc[1]
    assert row[j2] == max(b.summary["rms_abs_accel_mps2"])
    assert row[j1] == max(b.summary["peak_abs_accel_mps2"])
    # The schedule is no worse than the constant current it started from.
    assert row[j2] <= b.schedule.best_constant["j2"]["j2"]
    assert row["J12_diverged"] == 0


def test_bound_jobs_give_the_same_table_on_threads(bound_serial):
    pd.testing.assert_frame_equal(mre.sweep(**BOUND, threads=2), bound_serial)


@pytest.mark.slow
def test_bound_jobs_give_the_same_table_on_dask(bound_serial):
    with _local_dask() as (_, client):
        df = mre.sweep(**BOUND, client=client, batch_size=1)
    pd.testing.assert_frame_equal(df, bound_serial)
