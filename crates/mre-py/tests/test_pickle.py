"""Every native type pickles: process pools, joblib and Dask can take them."""

import pickle

import numpy as np
import pytest

import mre


def roundtrip(obj):
    return pickle.loads(pickle.dumps(obj))


def test_record_roundtrip_keeps_samples_name_and_source():
    r = mre.el_centro().scaled(0.5)
    s = roundtrip(r)
    assert s.name == r.name and s.source == r.source and s.dt == r.dt
    assert np.array_equal(s.accel, r.accel)


def test_isolator_and_structure_roundtrip():
    iso = mre.Isolator(k0=5e4, i_max=5.0)
    back = roundtrip(iso)
    assert back.params == iso.params and back.limits == iso.limits
    st = mre.Structure([20.0] * 5, [2e5] * 5, [200.0] * 5)
    b = roundtrip(st)
    assert b.n_floors == 5 and np.array_equal(b.masses, st.masses)


def test_controller_and_plant_roundtrip_give_the_same_numbers():
    c = mre.Controller("sliding-mode", config={"sim": {"ts": 0.005}})
    state = np.array([2e-3, 3e-3, 4e-3, 0.02, 0.03, 0.01])
    c2 = roundtrip(c)
    assert c2.name == "sliding-mode"
    assert c.step(state, 1.0)[0] == pytest.approx(c2.step(state, 1.0)[0], abs=0.0)
    p = mre.Plant(config={"isolator": {"k0": 5e4}}, base="isolated")
    p2 = roundtrip(p)
    a, b = p.step(state, 1e-3, [1.0, 1.0, 1.0], 2.0), p2.step(state, 1e-3, [1.0, 1.0, 1.0], 2.0)
    assert np.array_equal(a, b)
    f = mre.Plant(base="fixed")
    assert roundtrip(f).isolator_force(state) == 0.0
