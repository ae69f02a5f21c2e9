"""Packaging (issue 16 §1): the sdist holds every file the Rust sources compile in (the
bundled records live in the workspace's data/); the extras are declared; `python -m mre`
runs the main job through the extension. The full build and install from the sdist in a
fresh environment is `make py-sdist` (minutes: run by .ci/run)."""

import os
import pathlib
import re
import shutil
import subprocess
import sys
import tarfile

import pytest

import mre

ROOT = pathlib.Path(__file__).resolve().parents[3]
INCLUDE = re.compile(r'include_(?:str|bytes)!\((?:concat!\()?"([^"]+)"(?:,\s*\$file\))?')


def _included_files():
    """(source file, path inside the workspace) for every include_str!/include_bytes! of the
    crates the extension links, as the compiler sees the path (links not resolved: the
    sdist has crates/mre-sim/data as a folder); a `concat!("dir/", $file)` stands for every
    file under dir."""
    out = []
    for crate in ("mre-model", "mre-control", "mre-fit", "mre-sim", "mre-py"):
        for src in (ROOT / "crates" / crate / "src").rglob("*.rs"):
            for m in INCLUDE.finditer(src.read_text(encoding="utf-8")):
                seen = pathlib.Path(os.path.normpath(src.parent / m.group(1)))
                real = seen.resolve()
                if real.is_dir():
                    out += [(src, seen / p.relative_to(real)) for p in real.rglob("*")
                            if p.is_file()]
                else:
                    out.append((src, seen))
    return out


@pytest.mark.slow
def test_sdist_contains_what_the_sources_compile_in(tmp_path):
    maturin = shutil.which("maturin") or str(pathlib.Path(sys.executable).parent / "maturin")
    if not pathlib.Path(maturin).exists():
        pytest.skip("maturin is not installed in this environment")
    subprocess.run([maturin, "sdist", "--manifest-path", str(ROOT / "crates/mre-py/Cargo.toml"),
                    "--out", str(tmp_path)], check=True, capture_output=True)
    (sdist,) = tmp_path.glob("mre-*.tar.gz")
    with tarfile.open(sdist) as t:
        names = {n.split("/", 1)[1] for n in t.getnames() if "/" in n}
    included = _included_files()
    assert any("elcentro" in str(p) for _, p in included), "the bundled records were not found"
    missing = [f"{p.relative_to(ROOT)} (included by {src.relative_to(ROOT)})"
               for src, p in included if str(p.relative_to(ROOT)) not in names]
    assert not missing, "not in the sdist: " + ", ".join(missing)


def test_extras_are_declared():
    text = (ROOT / "crates/mre-py/pyproject.toml").read_text()
    for extra in ("pandas", "plot", "dask", "progress"):
        assert re.search(rf"^{extra} = \[", text, re.M), extra
    readme = (ROOT / "crates/mre-py/README.md").read_text()
    assert "mre-py[dask,plot,pandas]" in readme


def test_python_dash_m_mre_prints_the_main_table():
    r = subprocess.run([sys.executable, "-m", "mre", "--duration", "3"], capture_output=True,
                       text=True, check=True, cwd="/")
    lines = r.stdout.splitlines()
    assert lines[0] == "### elcentro x1 (3.00 s)"
    cmp = mre.main_comparison(duration=3.0)
    assert r.stdout.startswith(cmp.table_markdown)
    labels = list(cmp)
    assert labels[:2] == ["fixed-base", "passive-0A"] and "mpc-nn-band-first" in labels
    for label in labels:
        assert f"\n| {label} " in r.stdout, label


def test_main_job_equals_the_cli(mre_sim_bin, tmp_path):
    r = subprocess.run([mre_sim_bin, "compare", "--duration", "3", "--no-plots", "--quiet",
                        "--out", str(tmp_path)], capture_output=True, text=True, check=True)
    cmp = mre.main_comparison(duration=3.0)
    assert (tmp_path / "table.md").read_text() == cmp.table_markdown
    assert r.stdout.startswith(cmp.table_markdown)
