#!/usr/bin/env python3
"""The controller targets of issue 12, read off a suite run (benchmark goals, not tests).

Usage: benches/targets.py SUITE_CSV [--elcentro SUMMARY_JSON] [--seeds SEEDS_CSV]

SUITE_CSV is `suite.csv` from `mre-sim suite`; SUMMARY_JSON the `summary.json` of `mpc-nn` on
El Centro x1.0 (e.g. from `mre-sim compare`); SEEDS_CSV the seed report of `mre-sim train`.
Prints one markdown table: each target, the value measured, met or missed. Standard library
only, so it runs wherever the suite does.
"""

import argparse
import csv
import json
import statistics
import sys

LEVELS = (0.2, 0.3)  # issue 12: held-out records at PGA 0.2 and 0.3 g
BASELINE_ROLE = "best-constant"


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{path}: no rows")
    for key in ("set", "level_g", "configuration", "role", "J2_rms_accel_mps2"):
        if key not in rows[0]:
            sys.exit(f"{path}: no column `{key}` (is it a suite.csv?)")
    return rows


def num(s):
    return float(s) if s not in ("", None) else float("nan")


def held_out(rows, level):
    return [r for r in rows if r["set"] == "held-out" and abs(num(r["level_g"]) - level) < 1e-9]


def by_config(rows, name, key):
    """Values of `key` for configuration `name` (the best constant by its role), by record."""
    out = {}
    for r in rows:
        label = BASELINE_ROLE if r["role"] == "best-constant" else r["configuration"]
        if label == name:
            out[r["record"]] = num(r[key])
    return out


def median(vals):
    vals = [v for v in vals if v == v]
    return statistics.median(vals) if vals else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("suite_csv")
    ap.add_argument("--elcentro", help="summary.json of mpc-nn on El Centro x1.0")
    ap.add_argument("--seeds", help="seeds.csv of the network's training")
    a = ap.parse_args()
    rows = load(a.suite_csv)
    controllers = sorted({r["configuration"] for r in rows if r["role"] == "controller"})
    out = ["| target | level | measured | goal | met |", "|---|---|---|---|---|"]

    def line(name, level, value, goal, ok):
        mark = "yes" if ok else "**no**"
        out.append(f"| {name} | {level} | {value} | {goal} | {mark} |")

    for level in LEVELS:
        rs = held_out(rows, level)
        if not rs:
            continue
        nn = by_config(rs, "mpc-nn", "J2_rms_accel_mps2")
        an = by_config(rs, "mpc-analytic", "J2_rms_accel_mps2")
        if nn and an:
            ratio = median(nn.values()) / median(an.values())
            line("mpc-nn RMS / mpc-analytic RMS (medians)", f"{level} g", f"{ratio:.3f}", "≤ 1.05",
                 ratio <= 1.05)
        best = None
        for c in controllers:
            j2 = median(by_config(rs, c, "J2_vs_best_constant_for_J2").values())
            j1 = median(by_config(rs, c, "J1_vs_best_constant_for_J1").values())
            if best is None or j2 < best[1]:
                best = (c, j2, j1)
        if best:
            c, j2, j1 = best
            line(f"best controller ({c}) RMS vs best constant (median)", f"{level} g",
                 f"{j2:.3f}", "≤ 0.80", j2 <= 0.80)
            line(f"best controller ({c}) peak vs best constant (median)", f"{level} g",
                 f"{j1:.3f}", "≤ 0.90", j1 <= 0.90)
            j1s = {k: median(by_config(rs, k, "J1_vs_best_constant_for_J1").values()) for k in controllers}
            k = min(j1s, key=j1s.get)
            line(f"lowest peak ratio of any controller ({k})", f"{level} g", f"{j1s[k]:.3f}",
                 "≤ 0.90", j1s[k] <= 0.90)
        per_run = by_config(rs, "mpc-nn", "J2_vs_best_constant_for_J2")
        if per_run:
            worst = max(per_run.values())
            line("mpc-nn RMS vs best constant, worst held-out run", f"{level} g", f"{worst:.3f}",
                 "< 1 on every run", worst < 1.0)
        idle = by_config(rs, "mpc-nn", "idle_current_a")
        if idle:
            line("mpc-nn idle current, worst held-out run (A)", f"{level} g",
                 f"{max(idle.values()):.3f}", "≤ 0.2", max(idle.values()) <= 0.2)
    if a.elcentro:
        with open(a.elcentro) as f:
            s = json.load(f)
        tv = s.get("current_tv_a_per_s")
        lim = s.get("current_at_limit_fraction")
        idle = s.get("idle_current_a")
        tag = f"{s.get('controller')} El Centro x{s.get('scale')}"
        if tv is not None:
            line(f"{tag}: current total variation (A/s)", "-", f"{tv:.1f}", "≤ 52", tv <= 52)
        if lim is not None:
            line(f"{tag}: steps at 0 A or the ceiling", "-", f"{100 * lim:.1f} %", "< 5 %",
                 lim < 0.05)
        if idle is not None:
            line(f"{tag}: idle current (A)", "-", f"{idle:.3f}", "≤ 0.2", idle <= 0.2)
    if a.seeds:
        with open(a.seeds, newline="") as f:
            seeds = list(csv.DictReader(f))
        chosen = [r for r in seeds if r.get("chosen", "").lower() in ("true", "yes", "1", "*")]
        if chosen:
            r = chosen[0]
            nn_rms, an_rms = num(r["test_nn_force_rms_n"]), num(r["test_analytic_force_rms_n"])
            line(f"network force error RMS / analytic (test set, seed {r['seed']})", "-",
                 f"{nn_rms / an_rms:.2f} ({nn_rms:.2f} / {an_rms:.2f} N)", "≤ 2", nn_rms <= 2 * an_rms)
    print("\n".join(out))


if __name__ == "__main__":
    main()
