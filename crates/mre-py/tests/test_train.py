"""Training the inverse network from Python: the same weights file as `mre-sim train`, with
the same defaults."""

import inspect
import subprocess

import numpy as np
import pytest

import mre


def inverse_rows(n=400, seed=0, ts=5e-3):
    """Rows x, x(t − Ts), v, F with the current that produced F, from the Rust isolator model."""
    rng = np.random.default_rng(seed)
    iso = mre.Isolator()
    t = np.arange(n) * ts
    amp, w = 3e-3, 2 * np.pi * 1.7
    x = amp * np.sin(w * t)
    x_prev = amp * np.sin(w * (t - ts))
    v = amp * w * np.cos(w * t)
    current = rng.uniform(0, 1, n) * iso.safe_current(x)
    force = iso.force(x, v, current)
    return np.column_stack([x, x_prev, v, force]), current


def write_csv(path, inputs, current):
    lines = ["x_m,x_prev_m,v_mps,force_n,current_a"]
    for r, c in zip(inputs, current):
        lines.append(",".join(repr(float(v)) for v in (*r, c)))
    path.write_text("\n".join(lines) + "\n")


def test_train_inverse_equals_the_cli(mre_sim_bin, tmp_path):
    inputs, current = inverse_rows()
    data = tmp_path / "inverse.csv"
    write_csv(data, inputs, current)
    out = tmp_path / "w.json"
    subprocess.run([mre_sim_bin, "train", "--data", str(data), "--out", str(out), "--seed", "2",
                    "--max-epochs", "4", "--train-rows", "360", "--quiet"],
                   check=True, capture_output=True)
    res = mre.train_inverse(data, seed=2, max_epochs=4, train_rows=360)
    assert res.weights_json == out.read_text()
    assert res["epochs"] <= 4 and res["weights"]["architecture"]["hidden"] == 50
    saved = tmp_path / "py.json"
    res.save(saved)
    assert saved.read_text() == out.read_text()


def test_train_defaults_are_the_cli_defaults(mre_sim_bin, tmp_path):
    # 400 rows, fewer than the article's 66,060 training rows: neither side is given a split,
    # and both take TrainSplit::default() from Rust (90 % here).
    inputs, current = inverse_rows()
    data = tmp_path / "inverse.csv"
    write_csv(data, inputs, current)
    out = tmp_path / "w.json"
    subprocess.run([mre_sim_bin, "train", "--data", str(data), "--out", str(out),
                    "--max-epochs", "3", "--quiet"],
                   check=True, capture_output=True)
    res = mre.train_inverse(data, max_epochs=3)
    assert res.weights_json == out.read_text()
    assert res["weights"]["training"]["train_samples"] == 360
    # No default is restated in Python: every option is None there and comes from Rust.
    sig = inspect.signature(mre.train_inverse)
    assert all(p.default is None for p in sig.parameters.values())
    d = mre.train_defaults()
    assert set(d) <= set(sig.parameters)
    assert d["seed"] == res["weights"]["training"]["seed"] and d["train_rows"] is None


def test_train_from_arrays_fits(tmp_path):
    inputs, current = inverse_rows(n=600, seed=1)
    res = mre.train_inverse(inputs=inputs, current=current, seed=1, max_epochs=30)
    # Near x = 0 the force hardly depends on the current, so R² stays well below 1 on this
    # one-harmonic data; the network must still explain most of the variance.
    assert res["train_r2"] > 0.6 and res["val_r2"] > 0.6
    assert res["val_mse_a2"] < np.var(current[540:])
    assert res["weights"]["training"]["train_samples"] == 540


def test_train_errors(tmp_path):
    with pytest.raises(OSError) as e:
        mre.train_inverse(tmp_path / "none.csv")
    assert e.value.filename == str(tmp_path / "none.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("x_m,v_mps\n0,0\n")
    with pytest.raises(ValueError, match="x_prev_m"):
        mre.train_inverse(bad)
    inputs, current = inverse_rows(n=50)
    inputs[3, 2] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        mre.train_inverse(inputs=inputs, current=current)
    with pytest.raises(ValueError, match="shape"):
        mre.train_inverse(inputs=inputs[:, :3], current=current)
    with pytest.raises(ValueError, match="either"):
        mre.train_inverse()
