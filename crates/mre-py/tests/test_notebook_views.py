"""Notebook views (issue 23): compact reprs, `_repr_html_` pages that parse and hold the
numbers, and floor response spectra equal to the CLI's `floor_spectra.csv`."""

import csv
import html.parser
import subprocess

import numpy as np
import pytest

import mre


class _Page(html.parser.HTMLParser):
    """Collects table cells, SVG marks and checks that every opened tag is closed."""

    VOID = {"br", "hr", "img", "meta", "input", "link", "col"}
    SELF = {"rect", "line", "polyline", "path", "circle"}

    def __init__(self):
        super().__init__()
        self.stack, self.cells, self.marks, self.svgs = [], [], 0, 0
        self._cell = None

    def handle_starttag(self, tag, attrs):
        if tag == "svg":
            self.svgs += 1
        if tag in ("polyline", "rect"):
            self.marks += 1
        if tag in ("td", "th"):
            self._cell = ""
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag, attrs):
        if tag in ("polyline", "rect"):
            self.marks += 1

    def handle_endtag(self, tag):
        assert self.stack and self.stack[-1] == tag, f"</{tag}> closes {self.stack[-1:]}"
        self.stack.pop()
        if tag in ("td", "th"):
            self.cells.append(self._cell)
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data


def parse(page: str) -> _Page:
    p = _Page()
    p.feed(page)
    p.close()
    assert not p.stack, f"unclosed tags {p.stack}"
    assert "<script" not in page and "http://" not in page.replace(
        "http://www.w3.org/2000/svg", "")
    return p


@pytest.fixture(scope="module")
def cmp():
    return mre.compare(controllers=["fixed-base", "passive", "lyapunov"], duration=4.0)


def test_comparison_repr_is_a_few_lines_with_the_indices(cmp):
    text = repr(cmp)
    assert len(text) < 400, len(text)
    assert len(text.splitlines()) == 1 + len(cmp)
    j1 = max(cmp["lyapunov"]["peak_abs_accel_mps2"])
    assert f"{j1:.4g}" in text and "lyapunov" in text
    # Still the dict it was.
    assert cmp["passive"]["controller"] == "passive"


def test_comparison_html_parses_and_holds_the_numbers(cmp):
    page = parse(cmp._repr_html_())
    assert page.svgs == 1 and page.marks >= 2 * len(cmp)
    for name, s in cmp.items():
        assert name in page.cells
        assert f"{max(s['peak_abs_accel_mps2']):.4g}" in page.cells
        assert f"{max(s['rms_abs_accel_mps2']):.4g}" in page.cells


def test_identification_repr_is_compact(tmp_path):
    from test_identify import TRUE, write_tests

    data = tmp_path / "tests.csv"
    write_tests(data, mre.Isolator(**TRUE))
    ident = mre.identify(str(data))
    assert "report" in ident and len(str(dict(ident))) > 3 * len(repr(ident))  # all still there
    text = repr(ident)
    assert len(text) < 600, len(text)
    assert len(text.splitlines()) <= 3
    for k in ident.PARAM_NAMES:
        assert f"{k}=" in text
    assert f"{ident['k0']:.4g}" in text


def test_record_html_parses_and_holds_its_numbers():
    rec = mre.el_centro()
    page = parse(rec._repr_html_())
    assert page.svgs == 1 and page.marks >= 2
    assert f"{rec.pga_g:.4g}" in page.cells and rec.name in page.cells
    assert str(len(rec)) in page.cells


def test_sweep_table_shows_a_summary_in_notebooks():
    df = mre.sweep(records=["elcentro"], levels=[0.1, 0.2],
                   controllers=["fixed-base", "passive"], duration=3.0, threads=1)
    page = parse(df._repr_html_())
    assert page.svgs == 1
    j1 = next(c for c in df.columns if c.startswith("J1_"))
    for conf in ("fixed-base", "passive"):
        v = df.loc[df["configuration"] == conf, j1].to_numpy()
        assert conf in page.cells
        assert f"{np.median(v):.4g}" in page.cells and f"{v.max():.4g}" in page.cells
    # An ordinary DataFrame for everything else: selections are plain, pickling works.
    import pickle

    import pandas as pd

    assert type(df[df["configuration"] == "passive"]) is pd.DataFrame
    back = pickle.loads(pickle.dumps(df))
    assert type(back) is pd.DataFrame and back.equals(pd.DataFrame(df))


def test_floor_spectra_equal_the_cli_csv(mre_sim_bin, tmp_path):
    out = tmp_path / "run"
    subprocess.run([mre_sim_bin, "run", "--controller", "passive", "--duration", "6",
                    "--out", str(out)], check=True, capture_output=True)
    with open(out / "floor_spectra.csv", newline="") as f:
        rows = list(csv.reader(f))
    cli = np.array(rows[1:], dtype=float)
    res = mre.simulate(controller="passive", duration=6.0)
    s = res.floor_spectra()
    assert rows[0] == s.columns
    assert s.floor_psa_mps2.shape == (cli.shape[0], res.n_floors)
    np.testing.assert_allclose(s.to_array(), cli, rtol=1e-12, atol=0)
    # And from the run folder the CLI wrote, read back.
    again = mre.load_result(out).floor_spectra()
    np.testing.assert_allclose(again.to_array(), cli, rtol=1e-12, atol=0)
    # The same grid given explicitly gives the same numbers; the peak is read off the table.
    same = res.floor_spectra(periods=s.periods_s, zeta=0.05)
    np.testing.assert_array_equal(same.to_array(), s.to_array())
    psa, period = s.peak(3)
    assert psa == s.floor_psa_mps2[:, 2].max() and period in s.periods_s
    assert len(repr(s)) < 400
    parse(s._repr_html_())


def test_floor_spectra_refuse_bad_periods_and_damping():
    res = mre.simulate(controller="passive", duration=1.0)
    with pytest.raises(mre.MreError, match="period"):
        res.floor_spectra(periods=[0.1, -1.0])
    with pytest.raises(mre.MreError, match="damping"):
        res.floor_spectra(zeta=1.5)
    s = res.floor_spectra(periods=[0.5, 1.0], zeta=0.02)
    assert s.periods_s.tolist() == [0.5, 1.0] and s.zeta == 0.02
