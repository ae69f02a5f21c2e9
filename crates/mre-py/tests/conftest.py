"""Shared fixtures: the repository root, the `mre-sim` binary and a `mre-sim run` of it,
headless matplotlib."""

import json
import os
import pathlib
import shutil
import subprocess

import numpy as np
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


@pytest.fixture
def cli_run(mre_sim_bin, tmp_path):
    """`mre-sim run ARGS --out <tmp_path>/out` as a function of ARGS (strings; the command
    must succeed): returns the run's ``summary.json`` (a dict) and ``timeseries.csv`` (a
    structured array named by its header)."""

    def run(*args):
        out = tmp_path / "out"
        subprocess.run([mre_sim_bin, "run", *args, "--out", str(out)], check=True,
                       capture_output=True, text=True)
        summary = json.loads((out / "summary.json").read_text())
        ts = np.genfromtxt(out / "timeseries.csv", delimiter=",", names=True)
        return summary, ts

    return run
