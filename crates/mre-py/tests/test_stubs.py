"""The type stubs of the native module agree with it (mypy's stubtest; skipped without mypy)."""

import pathlib
import subprocess
import sys

import pytest


def test_stubs_match_the_extension():
    pytest.importorskip("mypy")
    allow = pathlib.Path(__file__).with_name("stubtest-allowlist.txt")
    r = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "mre._mre", "--allowlist", str(allow)],
        capture_output=True, text=True,
    )
    assert r.returncode == 0, r.stdout + r.stderr
