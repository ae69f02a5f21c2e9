"""mre: semi-active base isolation with a BTU-MRE isolator, from Python.

Thin bindings over the Rust toolkit (crates ``mre-model``, ``mre-control``, ``mre-sim``):
every number is computed in Rust; this package shapes the results as numpy arrays, and
offers pandas and matplotlib views when those packages are installed.

Units are SI throughout: m, s, kg, N, A; accelerations in m/s² (records in g are converted
with g = 9.80665 m/s²). Displacements and velocities are relative to the ground; accelerations
of the floors are absolute. Floor 1 rests on the isolator.

Quick start::

    import mre
    result = mre.simulate(mre.el_centro(), controller="passive", current_a=1.0)
    print(result.summary["peak_abs_accel_mps2"])
    fig, axes = result.plot()

Errors: bad input raises :class:`MreError` (a ``ValueError``), an unreadable file
:class:`MreFileError` (an ``OSError`` and an ``MreError``, with ``filename`` set); the message
is the Rust one and names what is wrong and where.

Table of contents (each a module of this package):

- :mod:`mre.runs`: :func:`simulate`, :func:`compare`, :func:`main_comparison`, :class:`Comparison`;
- :mod:`mre._planar`: :func:`simulate_planar` (the cabinet in plan on two pads), :class:`PlanarResult`;
- :mod:`mre.results`: :class:`SimulationResult`, :func:`load_result`, :class:`DivergedWarning`;
- :mod:`mre._spectra`: :class:`FloorSpectra` (``SimulationResult.floor_spectra()``);
- :mod:`mre._views`: the notebook views (``_repr_html_``, compact reprs);
- :mod:`mre._bound`: :func:`bound` (the physical limit: the clairvoyant current schedule), :class:`Schedule`;
- :mod:`mre._sweep`: :func:`sweep` (many runs in parallel) and :func:`index_definitions`;
- :mod:`mre.fitting`: :func:`campaign`, :func:`identify`, :func:`train_inverse` and their defaults;
- :mod:`mre.plotting`: the optional pandas / matplotlib imports and the figure labels;
- :mod:`mre._cli`: ``python -m mre`` (:func:`main`);
- ``mre._mre``: the compiled extension (records, models, controllers, the Rust loop).
"""

from __future__ import annotations

from typing import List

from ._mre import (
    FIXED_BASE,
    G,
    Controller,
    Isolator,
    MreError,
    MreFileError,
    Plant,
    Record,
    Structure,
    __version__,
    controllers,
    el_centro,
    load_record,
)
from ._cli import main
from ._bound import Schedule, bound
from ._sweep import index_definitions, sweep
from .fitting import (
    Identification,
    InverseTraining,
    campaign,
    identify,
    identify_defaults,
    train_defaults,
    train_inverse,
)
from .results import DivergedWarning, SimulationResult, load_result
from ._spectra import FloorSpectra
from .runs import Comparison, compare, main_comparison, simulate
from ._planar import PlanarResult, simulate_planar

__all__ = [
    "Comparison",
    "campaign",
    "load_result",
    "main",
    "sweep",
    "DivergedWarning",
    "Controller",
    "FIXED_BASE",
    "G",
    "Isolator",
    "MreError",
    "MreFileError",
    "Plant",
    "Record",
    "SimulationResult",
    "Structure",
    "__version__",
    "compare",
    "controllers",
    "el_centro",
    "Identification",
    "InverseTraining",
    "identify",
    "identify_defaults",
    "load_record",
    "simulate",
    "train_defaults",
    "train_inverse",
]
__all__ += ["index_definitions", "main_comparison", "bound", "Schedule"]
__all__ += ["FloorSpectra"]
__all__ += ["PlanarResult", "simulate_planar"]


def __dir__() -> List[str]:
    """``dir(mre)``: the public API only."""
    return sorted(__all__)
