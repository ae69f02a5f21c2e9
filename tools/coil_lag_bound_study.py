#!/usr/bin/env python3
"""What bounds the coil-lag target (issue 26; README nmpc "Coil lag, 20 ms").

Runs the clairvoyant J2 bound (`mre-sim bound --objective j2`) on every held-out record at
each level, once on the ideal loop and once through the coil's first-order lag
(`[coil] tau_s`, default 0.02 s: the schedule is the command, the coil follows it), with the
budget of the README's against-the-bound tables (starts best-constant and sliding-mode,
`--max-time` per start and stage, default 4 s). The J2-best constant of each bound is swept
on its own loop (lagged or not). It prints per record and level J2 / J2-best with and
without the lag, and per level the medians over the records and the J2 advantage the
clairvoyant schedule keeps through the lag,
    kept = (1 − median J2_lag/J2best_lag) / (1 − median J2_nolag/J2best_nolag),
the formula of the README's nmpc coil-lag tables. With `--max-iter` the bounds stop on
iterations (reproducible) rather than on wall time.

Usage: python3 tools/coil_lag_bound_study.py [--bin target/release/mre-sim]
       [--levels 0.1,0.2,0.3] [--tau 0.02] [--max-time 4] [--max-iter N]
       [--out out/coil-lag-bound]
Only the standard library. Sets RAYON_NUM_THREADS=1 (one thread per bound) unless set.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys

HELD_OUT = ["elcentro", "elcentro-270", "elcentro-chopra", "pacoima-164", "pacoima-254"]


def one_bound(args, record, pga, lagged):
    """One J2 bound; returns its bound.json (cached in its folder)."""
    name = f"{record}-{pga}g-{'lag' if lagged else 'nolag'}"
    out = os.path.join(args.out, name)
    done = os.path.join(out, "bound.json")
    if os.path.exists(done):
        with open(done, encoding="utf-8") as f:
            return json.load(f)
    cmd = [
        args.bin, "bound", "--record", record, "--pga", str(pga), "--objective", "j2",
        "--starts", "best-constant,sliding-mode", "--max-time", str(args.max_time),
        "--quiet", "--out", out,
    ]
    if args.max_iter:
        cmd += ["--max-iter", str(args.max_iter)]
    if lagged:
        os.makedirs(args.out, exist_ok=True)
        cfg = os.path.join(args.out, "lag.toml")
        with open(cfg, "w", encoding="utf-8") as f:
            f.write(f"[coil]\ntau_s = {args.tau}\n")
        cmd += ["--config", cfg]
    env = dict(os.environ)
    env.setdefault("RAYON_NUM_THREADS", "1")
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
    with open(done, encoding="utf-8") as f:
        return json.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", default="target/release/mre-sim")
    ap.add_argument("--levels", default="0.3,0.2,0.1")
    ap.add_argument("--tau", type=float, default=0.02)
    ap.add_argument("--max-time", type=float, default=4.0)
    ap.add_argument("--max-iter", type=int, default=0)
    ap.add_argument("--out", default="out/coil-lag-bound")
    args = ap.parse_args()
    levels = [float(x) for x in args.levels.split(",")]
    print("| PGA | record | no lag: J2/J2-best (best constant) | lag: J2/J2-best (best constant) |")
    print("|---|---|---|---|")
    per_level = {}
    for pga in levels:
        rows = []
        for rec in HELD_OUT:
            b0 = one_bound(args, rec, pga, False)
            b1 = one_bound(args, rec, pga, True)
            r0, r1 = b0["j2_vs_j2_best_constant"], b1["j2_vs_j2_best_constant"]
            c0, c1 = b0["best_constant_j2"], b1["best_constant_j2"]
            rows.append((r0, r1))
            print(
                f"| {pga} g | {rec} | {r0:.3f} ({c0['current_a']:.2f} A, {c0['j2']:.4f}) "
                f"| {r1:.3f} ({c1['current_a']:.2f} A, {c1['j2']:.4f}) |",
                flush=True,
            )
        per_level[pga] = rows
    print()
    print("| PGA | no lag: J2/J2-best median / worst | lag: J2/J2-best median / worst | kept |")
    print("|---|---|---|---|")
    for pga, rows in per_level.items():
        m0 = statistics.median(r[0] for r in rows)
        m1 = statistics.median(r[1] for r in rows)
        w0 = max(r[0] for r in rows)
        w1 = max(r[1] for r in rows)
        kept = (1.0 - m1) / (1.0 - m0) if m0 < 1.0 else float("nan")
        print(f"| {pga} g | {m0:.3f} / {w0:.3f} | {m1:.3f} / {w1:.3f} | {100 * kept:.0f} % |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
