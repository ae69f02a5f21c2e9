"""Run folders (issue 16 §2): `result.save(dir)` writes what `mre-sim run --out` writes,
`mre.load_result(dir)` reads both back; named signals and their labels."""

import json
import subprocess

import numpy as np
import pytest

import mre


@pytest.fixture(scope="module")
def result():
    return mre.simulate(controller="passive", current_a=1.5, duration=3.0)


def _same_summary(a, b):
    a, b = dict(a), dict(b)
    a.pop("wall_time_s"), b.pop("wall_time_s")
    assert a == b


def test_save_and_load_round_trip(result, tmp_path):
    result.save(tmp_path / "run")
    back = mre.load_result(tmp_path / "run")
    # timeseries.csv prints times with 6 decimals (they are multiples of dt).
    assert np.allclose(back.time, result.time, rtol=0, atol=5e-7)
    for name in ("ground_accel", "displacement", "velocity", "acceleration",
                 "current", "force_desired", "force_isolator"):
        a, b = getattr(result, name), getattr(back, name)
        assert a.shape == b.shape and a.dtype == b.dtype == np.float64, name
        # The CSV prints shortest round-trip decimals: the values come back exactly.
        assert np.array_equal(a, b, equal_nan=True), name
    assert back.summary == result.summary
    # Every counter comes back under its name (issue 20: one schema).
    assert back.counters == result.counters and back.counters["control_steps"] > 0
    # … all of them: the schema's names (issue 21, class 13: 12 of 16 were dropped once).
    assert sorted(back.counters) == sorted(mre._mre._counter_names()), sorted(back.counters)
    assert back.controller == "passive" and back.diverged_at_s is None


def test_fixed_base_round_trip_keeps_the_empty_cells(tmp_path):
    r = mre.simulate(controller="fixed-base", duration=1.0)
    r.save(tmp_path)
    lines = (tmp_path / "timeseries.csv").read_text().splitlines()
    assert lines[1].endswith(",,,")
    back = mre.load_result(tmp_path)
    assert np.isnan(back.current).all() and np.isnan(back.force_isolator).all()
    assert np.array_equal(back.acceleration, r.acceleration)


def test_save_writes_the_cli_files_byte_for_byte(mre_sim_bin, tmp_path):
    cli = tmp_path / "cli"
    subprocess.run([mre_sim_bin, "run", "--controller", "passive", "--current", "1.5",
                    "--duration", "3", "--out", str(cli)], check=True, capture_output=True)
    py = tmp_path / "py"
    mre.simulate(controller="passive", current_a=1.5, duration=3.0).save(py)
    assert (py / "timeseries.csv").read_bytes() == (cli / "timeseries.csv").read_bytes()
    a = json.loads((py / "summary.json").read_text())
    b = json.loads((cli / "summary.json").read_text())
    _same_summary(a, b)
    # Same layout too (key order, indentation): only the wall time differs.
    strip = [ln for ln in (py / "summary.json").read_text().splitlines() if "wall_time" not in ln]
    strip_cli = [ln for ln in (cli / "summary.json").read_text().splitlines()
                 if "wall_time" not in ln]
    assert strip == strip_cli


def test_load_reads_a_folder_written_by_the_cli(mre_sim_bin, tmp_path):
    subprocess.run([mre_sim_bin, "run", "--controller", "mpc-nn", "--duration", "2",
                    "--out", str(tmp_path)], check=True, capture_output=True)
    back = mre.load_result(tmp_path)
    r = mre.simulate(controller="mpc-nn", duration=2.0)
    assert back.controller == "mpc-nn"
    assert np.array_equal(back.displacement, r.displacement)
    assert np.array_equal(back.force_desired, r.force_desired, equal_nan=True)
    _same_summary(back.summary, r.summary)


def test_named_signals(result):
    n = result.n_steps
    assert result.state_labels == ["x1_m", "x2_m", "x3_m", "v1_mps", "v2_mps", "v3_mps"]
    assert result.input_labels == ["ag_mps2", "current_a"]
    assert result.output_labels == ["a1_mps2", "a2_mps2", "a3_mps2", "f_desired_n",
                                    "f_isolator_n"]
    assert result.states.shape == (n, 6)
    assert result.inputs.shape == (n, 2) and result.outputs.shape == (n, 5)
    assert np.array_equal(result.signal("v2_mps"), result.velocity[:, 1])
    assert np.array_equal(result.signal("current_a"), result.current)
    assert np.array_equal(result.signal("a3_mps2"), result.acceleration[:, 2])
    assert np.array_equal(result.signal("t_s"), result.time)
    # The labels are the timeseries.csv columns.
    df = result.to_pandas()
    for label in result.state_labels + result.input_labels + result.output_labels:
        assert np.array_equal(df[label].to_numpy(), result.signal(label), equal_nan=True)
    with pytest.raises(mre.MreError, match="unknown signal 'x9_m'"):
        result.signal("x9_m")


def test_a_too_long_duration_warns_and_runs_the_record():
    rec = mre.el_centro().truncated(1.0)
    with pytest.warns(RuntimeWarning, match="longer than the record"):
        r = mre.simulate(rec, controller="passive", duration=5.0)
    assert r.summary["duration_s"] == pytest.approx(1.0)


def test_structure_and_isolator_objects():
    s = mre.Structure(masses=[40.0, 30.0], stiffness=[2e5, 2e5], damping=[200.0, 200.0])
    iso = mre.Isolator(k0=6e4)
    r = mre.simulate(controller="passive", duration=1.0, structure=s, isolator=iso)
    assert r.n_floors == 2
    cfg = {"structure": {"masses": [40.0, 30.0], "stiffness": [2e5, 2e5],
                         "damping": [200.0, 200.0]}, "isolator": {"k0": 6e4}}
    same = mre.simulate(controller="passive", duration=1.0, config=cfg)
    assert np.array_equal(r.acceleration, same.acceleration)
    # The objects replace the defaults: another structure, another response.
    other = mre.simulate(controller="passive", duration=1.0, structure=s)
    assert not np.array_equal(other.acceleration, r.acceleration)
    six = mre.Structure(masses=[30.0] * 6, stiffness=[2.15e5] * 6, damping=[228.0] * 6)
    assert mre.simulate(controller="fixed-base", duration=0.5, structure=six).n_floors == 6


def test_record_spectrum():
    rec = mre.el_centro()
    periods, psa = rec.spectrum()
    assert periods.shape == psa.shape == (200,)
    assert periods[0] == pytest.approx(0.02) and periods[-1] == pytest.approx(5.0)
    # At a very short period the oscillator follows the ground: PSA tends to the PGA.
    p, a = rec.spectrum(periods=[0.02], zeta=0.05)
    assert a[0] == pytest.approx(rec.pga, rel=0.1)
    # More damping, less response.
    _, a2 = rec.spectrum(periods=[0.5], zeta=0.2)
    _, a05 = rec.spectrum(periods=[0.5], zeta=0.05)
    assert a2[0] < a05[0]


def test_campaign_makes_the_data_identify_reads(tmp_path):
    info = mre.campaign(tmp_path, seed=1)
    assert (tmp_path / "tests.csv").is_file() and (tmp_path / "inverse.csv").is_file()
    assert info["tests"] > 0 and info["inverse_rows"] > 0
    fit = mre.identify(info["tests_csv"])
    iso = mre.Isolator()
    # Data made with the article's isolator: the linear fit finds its stiffness back.
    assert fit["k0"] == pytest.approx(iso.params["k0"], rel=0.05)
    again = tmp_path / "again"
    mre.campaign(again, seed=1)
    assert (again / "tests.csv").read_bytes() == (tmp_path / "tests.csv").read_bytes()


def test_campaign_equals_the_cli(mre_sim_bin, tmp_path):
    subprocess.run([mre_sim_bin, "campaign", "--out", str(tmp_path / "cli"), "--seed", "3"],
                   check=True, capture_output=True)
    mre.campaign(tmp_path / "py", seed=3)
    for f in ("tests.csv", "inverse.csv"):
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f
