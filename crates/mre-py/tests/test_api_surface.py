"""The public surface (issue 16 §6): dir(mre) is the API, compare's labelled variants."""

import numpy as np
import pytest

import mre


def test_dir_shows_only_the_api():
    names = dir(mre)
    assert names == sorted(mre.__all__)
    for private in ("json", "np", "warnings", "dataclass", "field", "PathLike", "Any"):
        assert private not in names
    for public in ("simulate", "compare", "sweep", "load_result", "campaign", "Structure",
                   "Isolator", "Record", "main"):
        assert public in names
    # Everything listed exists.
    for n in mre.__all__:
        assert hasattr(mre, n), n


def test_labelled_variants_carry_their_settings():
    cmp = mre.compare(controllers={
        "fixed-base": {"controller": "fixed-base"},
        "passive-0A": {"controller": "passive", "current_a": 0.0},
        "passive-3A": {"controller": "passive", "current_a": 3.0},
    }, duration=3.0)
    assert list(cmp) == ["fixed-base", "passive-0A", "passive-3A"]
    assert cmp["passive-3A"]["controller"] == "passive-3A"
    assert cmp["passive-3A"]["peak_current_a"] == 3.0
    assert cmp["passive-0A"]["peak_current_a"] == 0.0
    one = mre.simulate(controller="passive", current_a=3.0, duration=3.0)
    assert cmp["passive-3A"]["peak_abs_accel_mps2"] == one.summary["peak_abs_accel_mps2"]
    assert [row["name"] for row in cmp.table] == list(cmp)
    assert "| passive-3A" in cmp.table_markdown


def test_keyword_settings_go_to_every_variant_that_takes_them():
    cmp = mre.compare(controllers={"a": {"controller": "passive"},
                                   "b": {"controller": "passive", "current_a": 2.0}},
                      duration=1.0, current_a=1.0)
    assert cmp["a"]["peak_current_a"] == 1.0
    assert cmp["b"]["peak_current_a"] == 2.0  # a variant's own setting goes on top


def test_a_list_of_names_still_works():
    cmp = mre.compare(controllers=("fixed-base", "passive"), duration=1.0)
    assert list(cmp) == ["fixed-base", "passive"] and cmp.table is not None
    assert mre.compare(controllers=["passive"], duration=1.0).table is None


def test_compare_accepts_structure_objects():
    s = mre.Structure(masses=[30.0, 30.0], stiffness=[2e5, 2e5], damping=[200.0, 200.0])
    cmp = mre.compare(controllers=["fixed-base", "passive"], duration=1.0, structure=s)
    assert len(cmp["passive"]["peak_abs_accel_mps2"]) == 2
    r = mre.simulate(controller="passive", duration=1.0, structure=s)
    assert np.max(np.abs(r.acceleration), axis=0).tolist() == cmp["passive"][
        "peak_abs_accel_mps2"]


def test_isolator_defaults_are_the_article_values():
    iso = mre.Isolator()
    assert iso.params["k0"] == pytest.approx(46.82e3)
    assert iso.limits["i_max"] == 6.0
    assert mre.Isolator(k0=5e4).params["k1"] == iso.params["k1"]
