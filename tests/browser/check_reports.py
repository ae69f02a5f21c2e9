#!/usr/bin/env python3
"""Loads each `report.html` in headless Debian chromium, from its file, and checks it the way a
reader sees it (DESIGN §15):

* no console error, no uncaught exception, no failed load and no fetch of anything but the
  file itself (the page must work offline);
* every figure (`figure.fig`) renders with a non-zero size and holds drawn lines;
* every table with a `data-csv` attribute holds that CSV file's cells, header and rows, cell
  for cell, as read back from the DOM;
* a screenshot (`--screenshots DIR`, PNG of the top of the page) is written.

The browser is driven through the DevTools protocol over a pipe (`--remote-debugging-pipe`,
file descriptors 3 and 4): no port is opened. Standard library only.

    python3 tests/browser/check_reports.py out/compare/report.html out/suite/report.html \
        --screenshots docs/figures
    python3 tests/browser/check_reports.py --self-test out/compare/report.html

`--self-test` plants defects in copies of a real report (a figure of zero size, a figure
without lines, a missing image, a changed table cell, a script error) and fails unless the
checker rejects every one of them and accepts the original.
"""

import argparse
import base64
import csv
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

CHROMIUM_CANDIDATES = ("chromium", "chromium-browser", "google-chrome")
TIMEOUT_S = 60.0
# Rendered width and height (CSS px) a figure must exceed (its 1 px border alone is 2 px).
MIN_FIGURE_PX = 10

PROBE_JS = r"""
(() => {
  const figs = [...document.querySelectorAll('figure.fig')].map(f => {
    const g = f.querySelector('svg, img');
    const r = g ? g.getBoundingClientRect() : {width: 0, height: 0};
    const lines = g && g.tagName.toLowerCase() === 'svg'
      ? (() => {
          // Lines and marks of non-zero extent; rectangles (heat-map cells, bars) count
          // beyond the first, which is the background.
          const ext = p => { const b = p.getBBox(); return b.width > 0 || b.height > 0; };
          const marks = [...g.querySelectorAll('polyline, path, polygon, circle, line')]
            .filter(ext).length;
          const rects = [...g.querySelectorAll('rect')].filter(ext).length;
          return marks + Math.max(0, rects - 1); })()
      : (g && g.naturalWidth > 0 ? 1 : 0);
    return {name: f.dataset.figure || '?', tag: g ? g.tagName.toLowerCase() : null,
            width: r.width, height: r.height, lines: lines,
            natural: g && g.tagName.toLowerCase() === 'img' ? g.naturalWidth : null};
  });
  const tables = [...document.querySelectorAll('table[data-csv]')].map(t => ({
    csv: t.dataset.csv,
    header: [...t.querySelectorAll('thead tr:first-child > *')].map(c => c.textContent),
    rows: [...t.querySelectorAll('tbody tr')].map(r => [...r.children].map(c => c.textContent)),
  }));
  return JSON.stringify({title: document.title, figures: figs, tables: tables,
                         height: document.documentElement.scrollHeight});
})()
"""


class Browser:
    """One headless chromium driven over the DevTools pipe."""

    def __init__(self, exe):
        self.profile = tempfile.mkdtemp(prefix="mre-browser-check-")
        to_chrome_r, self._to_chrome_w = os.pipe()
        self._from_chrome_r, from_chrome_w = os.pipe()

        def child_fds():
            # Chromium reads commands on fd 3 and writes answers on fd 4. Move both ends
            # out of the way first, in case one of them already is 3 or 4.
            r, w = os.dup(to_chrome_r), os.dup(from_chrome_w)
            os.dup2(r, 3)
            os.dup2(w, 4)

        args = [exe, "--headless", "--remote-debugging-pipe", "--disable-gpu",
                "--no-first-run", "--no-default-browser-check", "--disable-extensions",
                "--disable-background-networking", "--disable-sync",
                "--disable-component-update", "--hide-scrollbars",
                f"--user-data-dir={self.profile}", "about:blank"]
        if hasattr(os, "geteuid") and os.geteuid() == 0:
            args.insert(1, "--no-sandbox")
        self.proc = subprocess.Popen(args, pass_fds=(3, 4),
                                     preexec_fn=child_fds, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL)
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self._buf = b""
        self._id = 0
        self.events = []

    def _read_message(self, deadline):
        while b"\0" not in self._buf:
            if time.time() > deadline:
                raise TimeoutError("chromium did not answer in time")
            chunk = os.read(self._from_chrome_r, 1 << 20)
            if not chunk:
                raise RuntimeError("chromium closed the DevTools pipe (did it start?)")
            self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def call(self, method, params=None, session=None):
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._to_chrome_w, json.dumps(msg).encode() + b"\0")
        deadline = time.time() + TIMEOUT_S
        while True:
            m = self._read_message(deadline)
            if m.get("id") == self._id:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})
            self.events.append(m)

    def wait_event(self, method, session):
        deadline = time.time() + TIMEOUT_S
        for i, m in enumerate(self.events):
            if m.get("method") == method and m.get("sessionId") == session:
                del self.events[i]
                return m
        while True:
            m = self._read_message(deadline)
            if m.get("method") == method and m.get("sessionId") == session:
                return m
            self.events.append(m)

    def close(self):
        try:
            self.call("Browser.close")
        except Exception:  # noqa: BLE001 - closing anyway
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        shutil.rmtree(self.profile, ignore_errors=True)


def find_chromium():
    for name in CHROMIUM_CANDIDATES:
        p = shutil.which(name)
        if p:
            return p
    return None


def check_report(browser, report, screenshot=None):
    """Returns the list of problems of one report (empty: it passed)."""
    report = pathlib.Path(report).resolve()
    url = report.as_uri()
    problems = []
    target = browser.call("Target.createTarget", {"url": "about:blank"})["targetId"]
    session = browser.call("Target.attachToTarget",
                           {"targetId": target, "flatten": True})["sessionId"]
    browser.events.clear()
    for domain in ("Page", "Runtime", "Log", "Network"):
        browser.call(f"{domain}.enable", session=session)
    browser.call("Emulation.setDeviceMetricsOverride",
                 {"width": 1400, "height": 1000, "deviceScaleFactor": 1, "mobile": False},
                 session=session)
    browser.call("Page.navigate", {"url": url}, session=session)
    browser.wait_event("Page.loadEventFired", session)
    probe = browser.call("Runtime.evaluate", {"expression": PROBE_JS, "returnByValue": True},
                         session=session)
    info = json.loads(probe["result"]["value"])
    # Console errors, exceptions, failed loads, fetches other than the file itself.
    for m in browser.events:
        if m.get("sessionId") != session:
            continue
        meth, p = m.get("method"), m.get("params", {})
        if meth == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            problems.append("uncaught exception: "
                            + d.get("exception", {}).get("description", d.get("text", "?")))
        elif meth == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            problems.append("console error: " + " ".join(
                str(a.get("value", a.get("description", ""))) for a in p.get("args", [])))
        elif meth == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
            e = p["entry"]
            problems.append(f"console error ({e.get('source')}): {e.get('text')} {e.get('url', '')}")
        elif meth == "Network.requestWillBeSent":
            u = p.get("request", {}).get("url", "")
            if u != url and not u.startswith("data:"):
                problems.append(f"fetch of {u} (the page must be self-contained)")
        elif meth == "Network.loadingFailed":
            problems.append(f"failed load: {p.get('errorText')}")
    if not info["figures"]:
        problems.append("no figure on the page")
    for f in info["figures"]:
        if f["tag"] is None:
            problems.append(f"figure {f['name']}: no svg or img inside")
            continue
        # A border alone measures 2 px: a figure must be more than its frame.
        if f["width"] <= MIN_FIGURE_PX or f["height"] <= MIN_FIGURE_PX:
            problems.append(f"figure {f['name']}: rendered size {f['width']:g}x{f['height']:g} px")
        if f["lines"] == 0:
            problems.append(f"figure {f['name']}: nothing drawn (no line or mark of non-zero extent"
                            + (", image did not load)" if f["tag"] == "img" else ")"))
    # Tables against their CSV files.
    for t in info["tables"]:
        path = report.parent / t["csv"]
        try:
            with open(path, newline="", encoding="utf-8") as fh:
                rows = list(csv.reader(fh))
        except OSError as e:
            problems.append(f"table {t['csv']}: cannot read the CSV ({e})")
            continue
        header, body = rows[0], rows[1:]
        if t["header"] != header:
            problems.append(f"table {t['csv']}: header differs from the CSV's")
        if len(t["rows"]) != len(body):
            problems.append(f"table {t['csv']}: {len(t['rows'])} rows, the CSV has {len(body)}")
        for k, (dom, ref) in enumerate(zip(t["rows"], body)):
            if dom != ref:
                col = next((j for j, (a, b) in enumerate(zip(dom, ref)) if a != b), None)
                where = f"column {header[col]}: {dom[col]!r} vs CSV {ref[col]!r}" \
                    if col is not None else f"{len(dom)} cells vs {len(ref)}"
                problems.append(f"table {t['csv']}, row {k + 1} ({ref[0] if ref else '?'}): {where}")
                break
    if screenshot is not None:
        height = min(max(int(info["height"]), 600), 2400)
        shot = browser.call("Page.captureScreenshot",
                            {"format": "png", "captureBeyondViewport": True,
                             "clip": {"x": 0, "y": 0, "width": 1400, "height": height,
                                      "scale": 1}}, session=session)
        pathlib.Path(screenshot).write_bytes(base64.b64decode(shot["data"]))
    browser.call("Target.closeTarget", {"targetId": target})
    summary = (f"{len(info['figures'])} figures, {len(info['tables'])} CSV tables "
               f"({sum(len(t['rows']) for t in info['tables'])} rows)")
    return problems, summary


def plant_defects(report, workdir):
    """Copies of `report` (in `workdir`, with its CSV files) each with one planted defect."""
    src = pathlib.Path(report)
    html = src.read_text(encoding="utf-8")
    for f in src.parent.glob("*.csv"):
        shutil.copy(f, workdir / f.name)
    i = html.index("<figure class=\"fig\"")
    j = html.index("<svg", i)
    k = html.index("</svg>", j) + len("</svg>")
    cases = {
        "zero-size-figure": html[:j] + '<svg width="0" height="0"></svg>' + html[k:],
        "figure-without-lines": html[:j] + '<svg width="640" height="400"><text x="9" y="20">'
                                'broken</text></svg>' + html[k:],
        "missing-image": html[:j] + '<img src="no-such-figure.svg" alt="broken">' + html[k:],
        "script-error": html.replace("</body>", "<script>undefinedFunction()</script></body>"),
    }
    td = html.index("<td>", html.index("data-csv="))
    end = html.index("</td>", td)
    cases["changed-table-cell"] = html[:td] + "<td>999.999" + html[end:]
    out = {}
    for name, text in cases.items():
        p = workdir / f"{name}.html"
        p.write_text(text, encoding="utf-8")
        out[name] = p
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reports", nargs="+", help="report.html files")
    ap.add_argument("--screenshots", help="folder for one PNG per report")
    ap.add_argument("--self-test", action="store_true",
                    help="plant defects in copies of the first report; each must be rejected")
    args = ap.parse_args()
    exe = find_chromium()
    if exe is None:
        print("browser-check: no chromium found (apt-get install -y chromium)", file=sys.stderr)
        return 2
    start = time.time()
    browser = Browser(exe)
    failed = False
    try:
        if args.self_test:
            with tempfile.TemporaryDirectory(prefix="mre-planted-") as tmp:
                planted = plant_defects(args.reports[0], pathlib.Path(tmp))
                for name, path in planted.items():
                    problems, _ = check_report(browser, path)
                    if problems:
                        print(f"REJECTED (as it must be) planted defect `{name}`:")
                        for p in problems:
                            print(f"    {p}")
                    else:
                        print(f"FAIL: planted defect `{name}` was NOT detected")
                        failed = True
        for i, r in enumerate(args.reports):
            shot = None
            if args.screenshots:
                d = pathlib.Path(args.screenshots)
                d.mkdir(parents=True, exist_ok=True)
                shot = d / f"report_{pathlib.Path(r).resolve().parent.name}.png"
            problems, summary = check_report(browser, r, shot)
            size = pathlib.Path(r).stat().st_size
            if problems:
                failed = True
                print(f"FAIL {r} ({size / 1e6:.2f} MB, {summary}):")
                for p in problems:
                    print(f"    {p}")
            else:
                print(f"ok   {r} ({size / 1e6:.2f} MB, {summary})"
                      + (f", screenshot {shot}" if shot else ""))
    finally:
        browser.close()
    print(f"browser-check: {'FAILED' if failed else 'passed'} in {time.time() - start:.1f} s")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
