"""Run by `make py-sdist` with the interpreter of a fresh virtual environment into which the
sdist was installed, from outside the repository: the package works from the sdist alone."""

import os
import subprocess
import sys

import mre

here = os.path.dirname(os.path.abspath(mre.__file__))
assert "site-packages" in here, f"mre imported from {here}, not from the installed sdist"
# Every bundled record is compiled in (the data files travelled in the sdist).
for name in ("elcentro", "elcentro-270", "elcentro-chopra", "corralitos-000", "corralitos-090",
             "sylmar-090", "sylmar-360", "pacoima-164", "pacoima-254"):
    r = mre.simulate(name, controller="fixed-base", duration=0.5)
    assert r.summary["record"] == name, r.summary["record"]
# The main job, as a user runs it.
out = subprocess.run([sys.executable, "-m", "mre", "--duration", "5"], capture_output=True,
                     text=True, check=True).stdout
assert "| fixed-base |" in out and "| mpc-nn |" in out, out
print(out.splitlines()[0])
print("sdist smoke test passed:", mre.__version__, here)
