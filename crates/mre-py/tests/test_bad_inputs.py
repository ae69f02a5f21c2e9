"""The bad-input catalogue of the Python API (tests/bad_inputs/python.cases, one case a line):
each call must raise the named exception class with a message naming what is wrong and where,
never a PanicException and never an abort."""

import pathlib

import numpy as np
import pytest

import mre

CASES = pathlib.Path(__file__).resolve().parents[3] / "tests" / "bad_inputs" / "python.cases"


def _cases():
    out = []
    for n, line in enumerate(CASES.read_text().splitlines(), 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        cols = [c.strip() for c in line.split(" | ")]
        if len(cols) != 4:
            raise ValueError(f"python.cases line {n}: four columns expected, got {len(cols)}")
        case_id, exc, expr, expect = cols
        marks = []
        if exc.startswith("xfail:"):
            exc = exc[len("xfail:"):]
            marks.append(pytest.mark.xfail(strict=True, reason="open defect"))
        out.append(
            pytest.param(exc, expr, [e for e in expect.split(" && ") if e], id=case_id, marks=marks)
        )
    return out


def _exception_class(name):
    import builtins

    return getattr(mre, name, None) or getattr(builtins, name)


@pytest.mark.parametrize("exc, expr, expect", _cases())
def test_bad_input(tmp_path, exc, expr, expect):
    def w(name, text):
        p = tmp_path / name
        p.write_text(text, newline="")
        return str(p)

    cls = _exception_class(exc)
    with pytest.raises(BaseException) as info:
        eval(expr, {"mre": mre, "np": np, "d": tmp_path, "w": w})
    err = info.value
    # A Rust panic surfaces as pyo3's PanicException (a BaseException): never acceptable.
    assert type(err).__name__ != "PanicException", f"panic: {err}"
    assert isinstance(err, cls), f"raised {type(err).__name__}: {err}"
    msg = str(err)
    for e in expect:
        if e.startswith("!"):
            assert e[1:] not in msg, f"message must not contain {e[1:]!r}: {msg}"
        else:
            assert e in msg, f"message must contain {e!r}: {msg}"


def test_catalogue_is_big_enough():
    assert len(_cases()) >= 25


def test_safe_current_fails_closed_for_huge_deflections():
    iso = mre.Isolator()
    assert iso.safe_current(1e200) == 0.0
    assert iso.safe_current(-1e300) == 0.0
    assert iso.clamp_current(1e200, 6.0) == 0.0


def test_warnings_reach_the_summary():
    rec = mre.Record([0.0, 0.01, -0.02, 0.0], dt=20.0, name="ms-as-s")
    res = mre.simulate(rec, controller="passive", duration=0.05)
    assert any("time column in ms" in w for w in res.summary["warnings"]), res.summary
