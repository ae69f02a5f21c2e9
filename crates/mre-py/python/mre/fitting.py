"""The offline pipelines of ``mre-fit``: the synthetic bench-test :func:`campaign`, :func:`identify` (the eight isolator parameters) and :func:`train_inverse` (the network inverse)."""

from __future__ import annotations

import json
from os import PathLike
from typing import Any, Dict, Mapping, Optional, Sequence, Union

import numpy as np

from ._types import path_arg, type_error
from ._mre import (
    Isolator,
    _campaign,
    _identify,
    _identify_defaults,
    _train_defaults,
    _train_inverse,
)


def campaign(
    directory: Union[str, "PathLike[str]"],
    seed: int = 1,
    isolator: Optional[Isolator] = None,
    noise: Optional[float] = None,
    preset: str = "wide",
) -> Dict[str, Any]:
    """Synthesises bench-test data as ``mre-sim campaign`` does: writes ``tests.csv`` (for
    :func:`identify`), ``inverse.csv`` (for :func:`train_inverse`) and ``campaign.json`` into
    ``directory``. ``seed``: same seed, same files; ``isolator``: the device measured (default
    the article's parameters); ``noise``: force noise relative to each test's amplitude
    (default 0.015); ``preset``: ``"wide"`` (strokes to 15 mm, the default, as on the command
    line) or ``"article"`` (94 tests, 73,600 rows). Returns the counts and the paths."""
    import os

    d = path_arg("directory", directory)
    n_tests, n_samples, n_rows = _campaign(directory, seed, isolator, noise, preset)
    return {
        "tests": n_tests, "samples": n_samples, "inverse_rows": n_rows,
        "tests_csv": os.path.join(d, "tests.csv"), "inverse_csv": os.path.join(d, "inverse.csv"),
    }


class Identification(dict):
    """The result of :func:`identify`: the content of ``params.json`` as ``mre-sim identify``
    writes it: the eight parameters (SI) at the top level, ``std_error`` (same keys) and
    ``report`` (J, LM status, per-test errors, ...)."""

    PARAM_NAMES = ("k1", "k0", "sigma2", "sigma1", "sigma0", "alpha2", "alpha1", "alpha0")

    @property
    def params(self) -> Dict[str, float]:
        """The identified parameters (SI), the keyword arguments of :class:`Isolator`."""
        return {k: self[k] for k in self.PARAM_NAMES}

    def isolator(self, **limits: float) -> Isolator:
        """An :class:`Isolator` with the identified parameters (limits by keyword)."""
        return Isolator(**self.params, **limits)

    def __repr__(self) -> str:
        """The parameters with their standard errors and the fit's headline numbers (the
        whole report is ``self["report"]``)."""
        from ._views import identification_repr

        return identification_repr(self, self.PARAM_NAMES)


def identify(
    data: Union[str, "PathLike[str]"],
    method: Optional[str] = None,
    seed: Optional[int] = None,
    population: Optional[int] = None,
    generations: Optional[int] = None,
    estimate_velocity: Optional[bool] = None,
    velocity_window: Optional[int] = None,
    bounds: Union[None, str, "PathLike[str]", Mapping[str, Sequence[float]]] = None,
) -> Identification:
    """Identifies the eight isolator parameters from bench tests (DESIGN §5.4), as
    ``mre-sim identify`` does. Options left ``None`` take the Rust defaults
    (:func:`identify_defaults`), the ones the command line uses.

    Args:
        data: a ``tests.csv`` file: columns ``test_id``, ``time_s`` (s), ``displacement_m``
            (m), optional ``velocity_mps`` (m/s), ``current_a`` (A), ``force_n`` (N).
        method: ``"linear"`` (the default: bounded linear least squares, exact) or ``"hga"``
            (the article's genetic algorithm over the box, refined by Levenberg–Marquardt).
        seed: GA seed (method ``hga``; same seed, same result).
        population, generations: GA size (method ``hga``; defaults 80 and 300).
        estimate_velocity: estimate the velocity from the displacement for every test.
        velocity_window: half-window (samples) of that estimate; default chosen per test.
        bounds: the box (the GA's search space, the linear fit's constraint): a TOML file or
            a dict ``{"k0": [lo, hi], ...}`` (SI).

    Runs in Rust with the GIL released. Returns an :class:`Identification`; its
    ``report["method"]`` says which method ran.
    """
    text = _identify(data, method, seed, population, generations, estimate_velocity,
                     velocity_window, bounds)
    return Identification(json.loads(text))


def identify_defaults() -> Dict[str, Any]:
    """The defaults of :func:`identify` (and of ``mre-sim identify``), read from Rust."""
    return dict(_identify_defaults())


def train_defaults() -> Dict[str, Any]:
    """The defaults of :func:`train_inverse` (and of ``mre-sim train``), read from Rust;
    ``train_rows`` ``None`` means the article's 66,060 rows when there are more, else 90 %."""
    return dict(_train_defaults())


class InverseTraining(dict):
    """The result of :func:`train_inverse`: the fit (``train_mse_a2``, ``train_r2``,
    ``val_mse_a2``, ``val_r2``, ``epochs``, ``best_epoch``, ``stop``, ``time_s``) and
    ``weights``, the weights file as a dict; :meth:`save` writes it as ``mre-sim train`` does."""

    def __init__(self, raw: Dict[str, Any]):
        text = raw.pop("weights_json")
        super().__init__(raw)
        self["weights"] = json.loads(text)
        self._text = text

    @property
    def weights_json(self) -> str:
        """The weights file's text (pretty JSON, final newline)."""
        return self._text

    def save(self, path: Union[str, "PathLike[str]"]) -> None:
        """Writes the weights file (the format ``mre-sim`` and the firmware load)."""
        with open(path, "w", encoding="utf-8") as f:
            f.write(self._text)


def _floats(name: str, value: Any) -> np.ndarray:
    """An array-like of numbers as a contiguous float64 array (a str is a TypeError)."""
    if isinstance(value, (str, bytes)):
        raise type_error(name, "an array of numbers", value)
    try:
        return np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise type_error(name, "an array of numbers", value) from None


def train_inverse(
    data: Union[None, str, "PathLike[str]"] = None,
    *,
    inputs: Optional[np.ndarray] = None,
    current: Optional[np.ndarray] = None,
    seed: Optional[int] = None,
    max_epochs: Optional[int] = None,
    max_fail: Optional[int] = None,
    train_rows: Optional[int] = None,
    threads: Optional[int] = None,
    time_limit_s: Optional[float] = None,
    sample_period_s: Optional[float] = None,
) -> InverseTraining:
    """Trains the 4-50-1 neural-network inverse model (DESIGN §5.2: tanh hidden layer,
    Levenberg–Marquardt, early stopping on the validation rows), as ``mre-sim train`` does.
    Options left ``None`` take the Rust defaults (:func:`train_defaults`), the ones the
    command line uses.

    Args:
        data: an ``inverse.csv`` file with columns ``x_m``, ``x_prev_m`` (m), ``v_mps`` (m/s),
            ``force_n`` (N), ``current_a`` (A) — or, instead, ``inputs`` (n × 4:
            x, x(t − Ts), v, force) and ``current`` (n,) arrays.
        seed: seed of the weight initialisation (same seed, same weights; default 1).
        max_epochs, max_fail: epoch limit and early-stopping patience (defaults 1000, 6).
        train_rows: the first rows train, the rest validate; default 66,060 (the article's)
            when there are more rows, else 90 %.
        threads: worker threads (the result does not depend on them; default 2).
        time_limit_s: wall-clock limit (a run stopped by it is not reproducible).
        sample_period_s: Ts between ``x_prev`` and ``x`` (s), stored with the weights
            (default 5e-3).

    Runs in Rust with the GIL released.
    """
    arr = None if inputs is None else _floats("inputs", inputs)
    cur = None if current is None else _floats("current", current).tolist()
    raw = _train_inverse(data, arr, cur, seed, max_epochs, max_fail, train_rows, threads,
                         time_limit_s, sample_period_s)
    return InverseTraining(raw)
