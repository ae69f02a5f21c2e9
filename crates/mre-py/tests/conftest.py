"""Shared fixtures: the repository root, the `mre-sim` binary, headless matplotlib."""

import os
import pathlib
import shutil

import pytest

# Plots must work without a display.
os.environ.setdefault("MPLBACKEND", "Agg")

ROOT = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def repo_root() -> pathlib.Path:
    return ROOT


@pytest.fixture(scope="session")
def mre_sim_bin() -> str:
    """The `mre-sim` CLI: $MRE_SIM_BIN, else target/{release,debug}/mre-sim, else on PATH."""
    env = os.environ.get("MRE_SIM_BIN")
    candidates = [env] if env else []
    candidates += [str(ROOT / "target" / p / "mre-sim") for p in ("release", "debug")]
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    found = shutil.which("mre-sim")
    if found:
        return found
    pytest.skip("mre-sim binary not found: build it (cargo build -p mre-sim) or set MRE_SIM_BIN")
