"""Records: the bundled El Centro, files, and the errors on bad ones."""

import re

import numpy as np
import pytest

import mre


def test_el_centro_peer_is_the_design_record():
    r = mre.el_centro()
    assert r.name == "elcentro"
    assert r.dt == 0.01
    assert len(r) == 5372 and r.accel.shape == (5372,)
    assert r.accel.dtype == np.float64 and r.time.dtype == np.float64
    assert abs(r.pga_g - 0.2808) < 5e-5  # DESIGN §4
    assert np.isclose(r.pga, r.pga_g * mre.G, rtol=1e-15)
    assert np.isclose(np.abs(r.accel).max(), r.pga, rtol=0, atol=0)
    assert r.time[1] == 0.01 and np.isclose(r.time[-1], r.duration)


def test_el_centro_chopra():
    r = mre.el_centro("chopra")
    # The 1559-value digitization with a 0 prepended at t = 0 (data/README.md).
    assert r.dt == 0.02 and len(r) == 1560
    assert abs(r.pga_g - 0.3188) < 5e-5  # DESIGN §4


def test_unknown_version_is_a_value_error():
    with pytest.raises(ValueError, match="chopra"):
        mre.el_centro("kobe")


def test_load_record_reads_the_bundled_file_like_el_centro(repo_root):
    path = repo_root / "data" / "elcentro" / "RSN6_IMPVALL.I_I-ELC180-hor1.AT2"
    r = mre.load_record(path)
    assert np.array_equal(r.accel, mre.el_centro().accel)
    assert r.dt == 0.01


def test_missing_file_is_an_oserror_with_the_path(tmp_path):
    path = tmp_path / "nope.AT2"
    with pytest.raises(OSError) as e:
        mre.load_record(path)
    assert isinstance(e.value, mre.MreFileError)
    assert isinstance(e.value, mre.MreError)
    assert e.value.filename == str(path)
    assert str(path) in str(e.value)


def test_malformed_csv_names_the_problem(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("time (s),acc (g)\n0.0,0.1\n0.01,nan\n0.02,0.0\n")
    with pytest.raises(ValueError, match="not finite"):
        mre.load_record(p)
    p.write_text("time (s),acc (g)\n0.0,0.1\n0.01,0.2\n0.05,0.0\n")
    with pytest.raises(mre.MreError):
        mre.load_record(p)


def test_csv_in_g_is_converted(tmp_path):
    p = tmp_path / "ok.csv"
    p.write_text("time (s),acc (g)\n0.0,0.0\n0.01,0.5\n0.02,-1.0\n")
    r = mre.load_record(p)
    assert r.dt == pytest.approx(0.01)
    assert np.allclose(r.accel, [0.0, 0.5 * mre.G, -mre.G], rtol=1e-15)


def test_record_from_data_validates():
    r = mre.Record([0.0, 1.0, 3.0], dt=0.01, name="ramp")
    assert r.name == "ramp" and len(r) == 3
    # Interpolated as the simulator does: linear inside, 0 outside.
    assert r.accel_at(0.005) == pytest.approx(0.5)
    assert np.allclose(r.accel_at(np.array([0.015, 0.02, 0.5, -1.0])), [2.0, 3.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        mre.Record([0.0, float("nan")], dt=0.01)
    with pytest.raises(ValueError):
        mre.Record([], dt=0.01)
    with pytest.raises(ValueError):
        mre.Record([0.0, 1.0], dt=-0.01)
    with pytest.raises(ValueError):
        mre.Record(np.zeros((2, 2)), dt=0.01)


def test_scaled_and_truncated():
    r = mre.el_centro()
    s = r.scaled(2.0)
    assert np.array_equal(s.accel, 2.0 * r.accel)
    t = r.truncated(10.0)
    assert len(t) == 1001 and t.duration == pytest.approx(10.0)
    with pytest.raises(ValueError):
        r.scaled(float("inf"))


def test_load_record_takes_every_bundled_name():
    # Issue 21, class 13: the names its message lists are the names it takes.
    names = ["elcentro", "elcentro-270", "elcentro-chopra", "corralitos-000", "corralitos-090",
             "sylmar-090", "sylmar-360", "pacoima-164", "pacoima-254"]
    # … and every name the refusal of an unknown one lists.
    with pytest.raises(mre.MreError) as info:
        mre.load_record("nosuch")
    listed = [n for n in re.findall(r"[a-z]+(?:-[a-z0-9]+)*", str(info.value).split("bundled records:", 1)[-1])
              if any(n.startswith(p) for p in ("elcentro", "corralitos", "sylmar", "pacoima"))]
    assert set(names) <= set(listed), (listed, str(info.value))
    for name in sorted(set(names) | set(listed)):
        r = mre.load_record(name)
        assert r.name == name and len(r) > 100, name
