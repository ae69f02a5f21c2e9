#!/usr/bin/env python3
"""What bounds peak θ on the planar cabinet (issue 24; README "What bounds peak θ").

Runs `mre-sim run --planar` over the full two-pad grid of constant currents (0 to 6 A in
0.5 A steps, 169 runs a pair) on the held-out pairs at one level, with the default safety
clamp and with a weak one (`clamp_uncertainty = 0`, `min_stiffness_ratio = 0`), and prints
per pair: the best pair for peak θ alone (the per-record, θ-only pick), the best equal pair
for θ, the best pair for J1 corner and its θ. With `--timing` it also runs the θ-best and
the J1-corner-best pairs and the named laws once more and prints when the θ peak happens,
both pads' strokes and currents then, and each pad's peak stroke.

Usage: python3 tools/planar_theta_study.py [--bin target/release/mre-sim] [--pga 0.2]
       [--step 0.5] [--timing sliding-mode,planar-mpc-nn] [--out out/planar-theta]
Only the standard library; deterministic (the runs are).
"""

import argparse
import csv
import json
import os
import shutil
import subprocess
import sys

HELD_OUT = ["elcentro-pair", "pacoima-pair"]
WEAK_CLAMP = "[limits]\nclamp_uncertainty = 0.0\nmin_stiffness_ratio = 0.0\n"


def run(binary, out, pair, pga, args, config=None):
    """One planar run; returns (summary, folder)."""
    cmd = [binary, "run", "--planar", "--record", pair, "--pga", str(pga), "--out", out]
    cmd += args
    if config:
        cmd += ["--config", config]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def fmt(row):
    return (f"({row['a']:g}, {row['b']:g} A): peak θ {row['theta'] * 1e3:.2f} mrad, "
            f"J1 corner {row['corner']:.2f} m/s²")


def grid(binary, work, pair, pga, step, config):
    n = int(round(6.0 / step))
    rows = []
    for i in range(n + 1):
        for j in range(n + 1):
            a, b = i * step, j * step
            d = os.path.join(work, "grid-run")
            s = run(binary, d, pair, pga, ["--current", f"{a},{b}"], config)
            shutil.rmtree(d)
            if s.get("diverged_at_s") is not None:
                continue
            rows.append({"a": a, "b": b, "theta": s["peak_theta_rad"],
                         "corner": s["peak_corner_accel_mps2"]})
    return rows


def timing(binary, work, pair, pga, label, args):
    d = os.path.join(work, "timing-run")
    s = run(binary, d, pair, pga, args)
    with open(os.path.join(d, "timeseries.csv")) as f:
        r = list(csv.DictReader(f))
    shutil.rmtree(d)
    floors = sum(1 for k in r[0] if k.startswith("theta") and k.endswith("_rad"))
    th = [max(abs(float(x[f"theta{i}_rad"])) for i in range(1, floors + 1)) for x in r]
    k = max(range(len(th)), key=th.__getitem__)
    t = float(r[k]["t_s"])
    peaks = []
    for p in (1, 2):
        col = [float(x[f"stroke{p}_m"]) for x in r]
        kp = max(range(len(col)), key=col.__getitem__)
        peaks.append(f"{col[kp] * 1e3:.2f} mm at {float(r[kp]['t_s']):.2f} s")
    print(f"  {label}: peak θ {th[k] * 1e3:.2f} mrad at {t:.2f} s; strokes then "
          f"{float(r[k]['stroke1_m']) * 1e3:.2f} / {float(r[k]['stroke2_m']) * 1e3:.2f} mm, "
          f"currents {float(r[k]['current1_a']):.2f} / {float(r[k]['current2_a']):.2f} A; "
          f"peak strokes {peaks[0]}, {peaks[1]}; clamped steps "
          f"{[p['clamped_steps'] for p in s['pads']]}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default="target/release/mre-sim")
    ap.add_argument("--pga", type=float, default=0.2)
    ap.add_argument("--step", type=float, default=0.5)
    ap.add_argument("--timing", default="sliding-mode,planar-mpc-nn")
    ap.add_argument("--out", default="out/planar-theta")
    a = ap.parse_args()
    if not (0.0 < a.step <= 6.0) or abs(6.0 / a.step - round(6.0 / a.step)) > 1e-9:
        sys.exit(f"--step {a.step}: must divide 6 A")
    os.makedirs(a.out, exist_ok=True)
    weak = os.path.join(a.out, "weak-clamp.toml")
    with open(weak, "w") as f:
        f.write(WEAK_CLAMP)
    results = {}
    for pair in HELD_OUT:
        for name, config in (("default clamp", None), ("weak clamp", weak)):
            rows = grid(a.bin, a.out, pair, a.pga, a.step, config)
            results[f"{pair} {name}"] = rows
            bt = min(rows, key=lambda x: x["theta"])
            be = min((x for x in rows if x["a"] == x["b"]), key=lambda x: x["theta"])
            bc = min(rows, key=lambda x: x["corner"])
            print(f"{pair} at {a.pga} g, {name} ({len(rows)} pairs):")
            print(f"  best for θ: {fmt(bt)}")
            print(f"  best equal pair for θ: {fmt(be)}")
            print(f"  best for J1 corner: {fmt(bc)}")
            if name == "default clamp" and a.timing is not None:
                timing(a.bin, a.out, pair, a.pga, "θ-best pair",
                       ["--current", f"{bt['a']},{bt['b']}"])
                timing(a.bin, a.out, pair, a.pga, "J1-corner-best pair",
                       ["--current", f"{bc['a']},{bc['b']}"])
                for law in filter(None, a.timing.split(",")):
                    timing(a.bin, a.out, pair, a.pga, law, ["--controller", law])
    with open(os.path.join(a.out, "grid.json"), "w") as f:
        json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
