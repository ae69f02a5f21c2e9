"""Isolator and structure: closed forms, broadcasting, and errors on bad input."""

import numpy as np
import pytest

import mre

ARTICLE = dict(k1=6.44e3, k0=46.82e3, sigma2=-0.41, sigma1=14.0, sigma0=100.4,
               alpha2=-0.12e9, alpha1=-0.09e9, alpha0=1.80e9)  # DESIGN §2, SI


def closed_form_force(p, x, v, i):
    """F = k(I)x + c(I)v + α(I)x³, written out independently of the Rust code."""
    k = p["k0"] + p["k1"] * i
    c = p["sigma0"] + p["sigma1"] * i + p["sigma2"] * i**2
    a = p["alpha0"] + p["alpha1"] * i + p["alpha2"] * i**2
    return k * x + c * v + a * x**3


def test_defaults_are_the_article_values():
    iso = mre.Isolator()
    assert iso.params == ARTICLE
    assert iso.limits == {"i_max": 6.0, "min_stiffness_ratio": 0.5, "envelope_m": 5e-3}


def test_force_matches_the_closed_form_and_broadcasts():
    iso = mre.Isolator()
    x = np.linspace(-5e-3, 5e-3, 11)[:, None]       # (11, 1)
    i = np.array([0.0, 1.5, 3.0, 6.0])              # (4,)
    f = iso.force(x, 0.05, i)
    assert f.shape == (11, 4) and f.dtype == np.float64
    assert np.allclose(f, closed_form_force(ARTICLE, x, 0.05, i), rtol=1e-12, atol=1e-9)
    # Scalars in, float out; lists and ints accepted.
    s = iso.force(1e-3, 0.0, 2)
    assert isinstance(s, float)
    assert s == pytest.approx(closed_form_force(ARTICLE, 1e-3, 0.0, 2.0), rel=1e-12)
    assert iso.force([1e-3, 2e-3], 0, 0).shape == (2,)


def test_shapes_that_do_not_broadcast_are_errors():
    iso = mre.Isolator()
    with pytest.raises(ValueError, match="broadcast"):
        iso.force(np.zeros(3), np.zeros(4), 0.0)


def test_nan_in_arrays_is_an_error_naming_the_argument_and_index():
    iso = mre.Isolator()
    x = np.array([0.0, 1e-3, np.nan])
    with pytest.raises(ValueError, match=r"x must be finite.*\[2\]"):
        iso.force(x, 0.0, 1.0)
    with pytest.raises(ValueError, match="current"):
        iso.force(0.0, 0.0, [1.0, np.inf])
    with pytest.raises(mre.MreError, match="force"):
        iso.inverse(0.0, 0.0, np.nan)
    with pytest.raises(ValueError):
        iso.safe_current([np.nan])


def test_band_contains_every_safe_force_and_inverse_round_trips():
    iso = mre.Isolator()
    rng = np.random.default_rng(1)
    x = rng.uniform(-5e-3, 5e-3, 200)
    v = rng.uniform(-0.3, 0.3, 200)
    lo, hi = iso.band(x, v)
    assert lo.shape == hi.shape == (200,) and np.all(lo <= hi)
    isafe = iso.safe_current(x)
    for frac in np.linspace(0, 1, 11):
        f = iso.force(x, v, frac * isafe)
        assert np.all(f >= lo - 1e-9 * (1 + abs(lo))) and np.all(f <= hi + 1e-9 * (1 + abs(hi)))
    i = 0.37 * isafe
    f = iso.force(x, v, i)
    i2 = iso.inverse(x, v, f)
    assert np.allclose(iso.force(x, v, i2), f, rtol=1e-9, atol=1e-6)
    assert np.all((i2 >= 0) & (i2 <= isafe + 1e-12))


def test_safe_current_keeps_half_the_stiffness():
    iso = mre.Isolator()
    assert iso.safe_current(0.0) == 6.0
    x = 4e-3
    i = iso.safe_current(x)
    assert 0 < i < 6
    # The clamp holds for the ±20 % box (issue 25): it binds at the box's stiffness-lowering
    # corner (k1, k0, alpha0 at 0.8x; alpha1, alpha2 at 1.2x), at half that corner's k0 ...
    corner = mre.Isolator(**{k: v * (0.8 if v > 0 else 1.2) for k, v in ARTICLE.items()})
    assert corner.tangent_stiffness(x, i) == pytest.approx(0.5 * 0.8 * ARTICLE["k0"], rel=1e-9)
    # ... and the nominal device keeps more than half of its own.
    assert iso.tangent_stiffness(x, i) > 0.5 * ARTICLE["k0"]
    assert iso.clamp_current(x, 6.0) == pytest.approx(i)
    assert iso.clamp_current(x, -1.0) == 0.0


def test_bad_parameters_name_the_parameter():
    with pytest.raises(ValueError, match="k0"):
        mre.Isolator(k0=-1.0)
    with pytest.raises(ValueError, match="alpha1"):
        mre.Isolator(alpha1=float("nan"))
    with pytest.raises(ValueError, match="min_stiffness_ratio"):
        mre.Isolator(min_stiffness_ratio=1.5)
    with pytest.raises(TypeError):
        mre.Isolator(6.44e3)  # keyword-only


def test_cabinet_modes_match_numpy_eigenvalues():
    s = mre.Structure()
    f = s.modal_frequencies()
    assert f.shape == (3,) and abs(f[0] - 6.0) < 0.01  # DESIGN §3
    m, k = s.mass_matrix(), s.stiffness_matrix("fixed")
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(m, k)).real)
    assert np.allclose(f, np.sqrt(w2) / (2 * np.pi), rtol=1e-10)
    # On the isolator with no base spring the structure floats: a zero mode.
    assert abs(s.modal_frequencies(base_stiffness=0.0)[0]) < 1e-6
    assert s.total_mass == 90.0 and s.n_floors == 3


@pytest.mark.parametrize("n", [1, 2, 4, 5, 6])
def test_one_to_six_floors(n):
    rng = np.random.default_rng(n)
    m = rng.uniform(10, 50, n)
    k = rng.uniform(1e5, 3e5, n)
    s = mre.Structure(m, k, np.zeros(n))
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(s.mass_matrix(), s.stiffness_matrix())).real)
    assert np.allclose(s.modal_frequencies(), np.sqrt(w2) / (2 * np.pi), rtol=1e-9)
    kc = s.stiffness_matrix("isolated")
    assert kc[0, 0] == pytest.approx(k[1] if n > 1 else 0.0)


def test_bad_structures_name_what_is_wrong():
    with pytest.raises(ValueError, match=r"floor mass \(kg\) \[2\] must be > 0"):
        mre.Structure([30.0, -30.0, 30.0], [2e5] * 3, [228.0] * 3)
    with pytest.raises(ValueError, match="damping"):
        mre.Structure([30.0] * 3, [2e5] * 3, [228.0, -1.0, 0.0])
    with pytest.raises(ValueError, match="same length"):
        mre.Structure([30.0] * 3, [2e5] * 2, [228.0] * 3)
    with pytest.raises(ValueError, match="1 to 6 floors"):
        mre.Structure([30.0] * 7, [2e5] * 7, [0.0] * 7)
    with pytest.raises(ValueError, match="finite"):
        mre.Structure([30.0, float("nan"), 30.0], [2e5] * 3, [0.0] * 3)
