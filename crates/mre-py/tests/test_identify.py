"""Identification from Python: recovers known parameters from synthetic bench tests, by both
methods; the defaults are the CLI's."""

import inspect
import json
import subprocess

import numpy as np
import pytest

import mre

TRUE = dict(k1=7.0e3, k0=42.0e3, sigma2=-0.5, sigma1=12.0, sigma0=110.0,
            alpha2=-0.10e9, alpha1=-0.08e9, alpha0=2.0e9)


def write_tests(path, iso, with_velocity=True):
    """Harmonic tests at several amplitudes, frequencies and constant currents; the forces
    come from the Rust model (mre.Isolator), without noise."""
    lines = ["test_id,time_s,displacement_m," + ("velocity_mps," if with_velocity else "")
             + "current_a,force_n"]
    dt = 1e-3
    for j, (amp, freq, cur) in enumerate([(2e-3, 2.0, 0.0), (3e-3, 4.0, 2.0),
                                          (1.5e-3, 6.0, 4.0), (4e-3, 1.0, 6.0),
                                          (2.5e-3, 8.0, 3.0)]):
        t = np.arange(0, 2.0, dt)
        w = 2 * np.pi * freq
        x = amp * np.sin(w * t)
        v = amp * w * np.cos(w * t)
        f = iso.force(x, v, np.full_like(t, cur))
        for k in range(t.size):
            vel = f"{float(v[k])!r}," if with_velocity else ""
            lines.append(f"T{j},{float(t[k])!r},{float(x[k])!r},{vel}{cur!r},{float(f[k])!r}")
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("method", ["linear", "hga"])
def test_identify_recovers_known_parameters(tmp_path, method):
    iso = mre.Isolator(**TRUE)
    data = tmp_path / "tests.csv"
    write_tests(data, iso)
    res = mre.identify(data, method=method, seed=3, population=40, generations=40)
    assert res["report"]["method"] == method
    assert set(res.params) == set(TRUE)
    for k, v in TRUE.items():
        assert res[k] == pytest.approx(v, rel=1e-6), k
    assert set(res["std_error"]) == set(TRUE)
    assert res["report"]["samples"] == 5 * 2000
    assert res["report"]["rms_error_n"] < 1e-6
    # The identified isolator predicts the forces.
    fitted = res.isolator()
    assert fitted.force(2e-3, 0.1, 1.0) == pytest.approx(iso.force(2e-3, 0.1, 1.0), rel=1e-6)
    # Deterministic: same seed, same numbers.
    again = mre.identify(data, method=method, seed=3, population=40, generations=40)
    assert again.params == res.params


def test_methods_agree_and_default_is_linear(tmp_path):
    data = tmp_path / "tests.csv"
    write_tests(data, mre.Isolator(**TRUE))
    lin = mre.identify(data)
    assert lin["report"]["method"] == "linear" == mre.identify_defaults()["method"]
    assert "hga" not in lin["report"] and lin["report"]["linear"]["at_bounds"] == []
    hga = mre.identify(data, method="hga", population=40, generations=40)
    assert "ga_evaluations" in hga["report"]["hga"]
    for k in TRUE:
        assert hga[k] == pytest.approx(lin[k], rel=1e-6), k
    with pytest.raises(ValueError, match="simplex"):
        mre.identify(data, method="simplex")


def test_identify_defaults_are_the_cli_defaults(mre_sim_bin, tmp_path):
    data = tmp_path / "tests.csv"
    write_tests(data, mre.Isolator(**TRUE))
    out = tmp_path / "params.json"
    subprocess.run([mre_sim_bin, "identify", "--data", str(data), "--out", str(out)],
                   check=True, capture_output=True)
    assert dict(mre.identify(data)) == json.loads(out.read_text())
    # No default is restated in Python: every option is None there and comes from Rust.
    sig = inspect.signature(mre.identify)
    assert all(p.default is None for n, p in sig.parameters.items() if n != "data")
    d = mre.identify_defaults()
    assert d["seed"] == 1 and d["population"] == 80 and d["generations"] == 300


def test_identify_errors(tmp_path):
    missing = tmp_path / "none.csv"
    with pytest.raises(OSError) as e:
        mre.identify(missing)
    assert e.value.filename == str(missing)
    bad = tmp_path / "bad.csv"
    bad.write_text("test_id,time_s,displacement_m,current_a\nA,0,0,0\n")
    with pytest.raises(ValueError, match="force_n"):
        mre.identify(bad)
    data = tmp_path / "tests.csv"
    write_tests(data, mre.Isolator())
    with pytest.raises(ValueError, match="k0"):
        mre.identify(data, bounds={"k0": [5e4, 1e4]}, population=10, generations=2)
