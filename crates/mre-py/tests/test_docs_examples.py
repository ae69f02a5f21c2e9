"""Every Python snippet of the module's README and every script of examples/ runs (issue 16
§7): documentation that cannot drift from the code."""

import os
import pathlib
import re
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
READMES = [ROOT / "crates/mre-py/README.md", ROOT / "README.md"]
# Arguments that keep each example short (a smoke run); every script must be listed.
EXAMPLE_ARGS = {
    "compare.py": ["--duration", "2", "--out", "{tmp}/compare.png"],
    "step_overhead.py": ["passive", "--n", "2000"],
    "sweep.py": ["--smoke", "--out", "{tmp}/sweep"],
}


def _snippets():
    out = []
    for readme in READMES:
        text = readme.read_text(encoding="utf-8")
        for k, m in enumerate(re.finditer(r"```python\n(.*?)```", text, re.S)):
            out.append(pytest.param(m.group(1), id=f"{readme.parent.name}-{k}"))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("code", _snippets())
def test_readme_snippet_runs(code, tmp_path, monkeypatch):
    pytest.importorskip("pandas")
    pytest.importorskip("matplotlib")
    monkeypatch.chdir(tmp_path)
    # A snippet may use files of an earlier one (bench/tests.csv): run them in order, each in
    # a fresh namespace, from the same scratch folder.
    exec(compile(code, "<README snippet>", "exec"), {"__name__": "__readme__"})


@pytest.mark.slow
def test_the_dask_snippet_runs_as_a_script(tmp_path):
    """The README's Dask snippet, saved as a file and run as a script (`__name__ ==
    "__main__"`, worker processes that import it again): issue 21, class 13."""
    try:
        import dask  # noqa: F401
        import distributed  # noqa: F401
    except ImportError:
        pytest.skip("dask[distributed] is not installed (pip install 'dask[distributed]')")
    pytest.importorskip("pandas")
    snippets = [p.values[0] for p in _snippets() if "LocalCluster" in p.values[0]]
    assert len(snippets) == 1, "one README snippet starts a Dask cluster"
    assert 'if __name__ == "__main__":' in snippets[0]
    script = tmp_path / "dask_sweep.py"
    script.write_text(snippets[0] + '\nprint("dask snippet done")\n', encoding="utf-8")
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                       cwd=tmp_path, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "dask snippet done" in r.stdout


def test_every_example_is_listed():
    scripts = sorted(p.name for p in (ROOT / "examples").glob("*.py"))
    assert scripts == sorted(EXAMPLE_ARGS)


@pytest.mark.slow
@pytest.mark.parametrize("script", sorted(EXAMPLE_ARGS))
def test_example_runs(script, tmp_path):
    pytest.importorskip("pandas")
    pytest.importorskip("matplotlib")
    args = [a.format(tmp=tmp_path) for a in EXAMPLE_ARGS[script]]
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, str(ROOT / "examples" / script), *args],
                       capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    if script == "sweep.py":
        for f in ("current_sweep.svg", "suite_j1.svg", "run_mpc_nn.png", "compare.png",
                  "suite.csv"):
            assert (tmp_path / "sweep" / f).stat().st_size > 500, f
        assert "identical tables" in r.stdout
