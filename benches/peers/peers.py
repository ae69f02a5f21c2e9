#!/usr/bin/env python3
"""Peer comparison of the control loop: the project's solvers and network against the tools a
user would otherwise pick, on the same problems, in one run (`make bench-peers`).

1. MPC QPs: `mre-sim export-qps` writes the condensed QPs of an El Centro `mpc-nn` run (Clarabel
   in the loop, NN inverse, device actuator) as JSON lines; OSQP solves them in order,
   warm-started (set up once, `update(q, l, u)` per step), timed by its own `solve_time` (+
   `polish_time`); `mre-peers qps` times the fixed-size solver and Clarabel on the same file.
2. NN inference: the 4-50-1 network of `data/nn_inverse.json` on the validation inputs of the
   default campaign, numpy (single call and one batched matrix pass) against the Rust `Mlp`
   (`mre-peers nn`), per sample.
3. LM training: the same subset of `inverse.csv`, the same normalisation and the same seeded
   Nguyen–Widrow start, `scipy.optimize.least_squares(method="lm")` with the analytic Jacobian
   against `mre_fit::train::lm::train` (`mre-peers train`): time to the same validation MSE.

The script installs nothing: the Makefile target runs it in a virtual environment with numpy,
scipy and osqp. Binaries: `target/release/mre-sim` and `target/release/mre-peers` (built by the
Makefile). Prints side-by-side tables; `--json FILE` also writes the numbers.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import osqp
import scipy
import scipy.sparse as sp
from scipy.optimize import least_squares

ROOT = Path(__file__).resolve().parents[2]
BIN = ROOT / "target" / "release"
OUT = ROOT / "target" / "peers"


def run_json(args: list[str]) -> dict:
    """Runs a project binary and parses the JSON object it prints last."""
    p = subprocess.run(args, check=True, capture_output=True, text=True)
    return json.loads(p.stdout.strip().splitlines()[-1])


def pct(a: list[float] | np.ndarray, q: float) -> float:
    """Percentile by the nearest rank, as the Rust side computes it."""
    s = np.sort(np.asarray(a, dtype=float))
    return float(s[int(round((len(s) - 1) * q))]) if len(s) else float("nan")


def table(title: str, header: list[str], rows: list[list[str]]) -> None:
    w = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    print(f"\n{title}")
    print("  ".join(h.ljust(w[i]) for i, h in enumerate(header)))
    print("  ".join("-" * x for x in w))
    for r in rows:
        print("  ".join(c.ljust(w[i]) for i, c in enumerate(r)))


# ---------------------------------------------------------------------------------------------
# 1. MPC QPs


def osqp_sequence(lines: list[dict], eps: float) -> dict:
    """Solves the QPs in order with one OSQP instance, warm-started from the previous step."""
    h = np.array(lines[0]["H"])
    a = np.array(lines[0]["A"])
    solver = osqp.OSQP()
    solver.setup(
        P=sp.csc_matrix(np.triu(h)),
        q=np.array(lines[0]["g"]),
        A=sp.csc_matrix(a),
        l=np.array(lines[0]["lb"]),
        u=np.array(lines[0]["ub"]),
        eps_abs=eps,
        eps_rel=eps,
        max_iter=100000,
        polishing=True,
        warm_starting=True,
        verbose=False,
    )
    times, iters, wall, first = [], [], [], []
    # OSQP's C code prints a polishing note on stdout even when not verbose: silence fd 1.
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    try:
        for ln in lines:
            if not np.array_equal(np.array(ln["H"]), h):
                raise SystemExit(f"QP {ln['k']}: H differs from the first QP's (not one sequence)")
            t0 = time.perf_counter()
            solver.update(q=np.array(ln["g"]), l=np.array(ln["lb"]), u=np.array(ln["ub"]))
            r = solver.solve()
            wall.append((time.perf_counter() - t0) * 1e6)
            times.append((r.info.solve_time + r.info.polish_time) * 1e6)
            iters.append(r.info.iter)
            first.append((r.info.status, float(r.x[0])))
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(devnull)
        os.close(saved)
    du0, du0_fixed, bad = 0.0, 0.0, 0
    for ln, (status, x0) in zip(lines, first):
        if status not in ("solved", "solved inaccurate"):
            bad += 1
            continue
        du0 = max(du0, abs(x0 - ln["u_clarabel"][0]))
        du0_fixed = max(du0_fixed, abs(x0 - ln["u_fixed"][0]))
    return {
        "solves": len(times),
        "median_us": pct(times, 0.5),
        "p99_us": pct(times, 0.99),
        "median_wall_us": pct(wall, 0.5),
        "mean_iter": float(np.mean(iters)),
        "max_iter": int(np.max(iters)),
        "max_du0": du0,
        "max_du0_vs_fixed": du0_fixed,
        "failed": bad,
        "eps": eps,
    }


def bench_qps(args: argparse.Namespace) -> dict:
    res = {}
    for n in args.horizons:
        f = OUT / f"qps{n}.jsonl"
        cmd = [str(BIN / "mre-sim"), "export-qps", "--out", str(f), "--horizon", str(n)]
        if args.duration:
            cmd += ["--duration", str(args.duration)]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        lines = [json.loads(x) for x in f.read_text().splitlines()]
        rust = run_json([str(BIN / "mre-peers"), "qps", str(f), str(args.repeat)])
        u_max = rust["u_max"]
        o = osqp_sequence(lines, args.osqp_eps)
        # The stored pair itself: how far the two backends' first moves are apart.
        pair = max(abs(x["u_clarabel"][0] - x["u_fixed"][0]) for x in lines)
        res[n] = {"rust": rust, "osqp": o, "u_max": u_max, "stored_pair_du0": pair}
        tol = 1e-3 * u_max
        rows = []
        for name, r in (("fixed (Rust)", rust["fixed"]), ("clarabel (Rust)", rust["clarabel"]), ("osqp", o)):
            rows.append([
                name,
                f"{r['median_us']:.2f}",
                f"{r['p99_us']:.2f}",
                f"{r['mean_iter']:.1f}",
                f"{o['median_us'] / r['median_us']:.1f}x",
                f"{r['max_du0']:.3g}",
                f"{r['max_du0_vs_fixed']:.3g}",
                "yes" if min(r["max_du0"], r["max_du0_vs_fixed"]) <= tol else "NO",
                str(r.get("failed_solves", r.get("failed", "?"))),
            ])
        table(
            f"MPC QPs, N = {n}: {len(lines)} QPs of El Centro mpc-nn (OSQP eps {o['eps']:g}, "
            f"OSQP wall incl. Python {o['median_wall_us']:.1f} us median; largest first-move "
            f"difference from the stored solutions, tolerance 1e-3*u_max = {tol:g} N; stored fixed-vs-clarabel {pair:.3g} N)",
            ["solver", "median us", "p99 us", "iter", "osqp/this", "du0 vs clarabel N", "du0 vs fixed N", "<=tol", "failed"],
            rows,
        )
    return res


# ---------------------------------------------------------------------------------------------
# 2. NN inference


def load_net(path: Path) -> dict:
    w = json.loads(path.read_text())
    n, l = w["normalisation"], w["layers"]
    return {
        "in_min": np.array(n["input_min"]),
        "in_max": np.array(n["input_max"]),
        "out_min": float(n["output_min"]),
        "out_max": float(n["output_max"]),
        "w1": np.array(l["w1"]),
        "b1": np.array(l["b1"]),
        "w2": np.array(l["w2"]),
        "b2": float(l["b2"]),
    }


def forward(net: dict, x: np.ndarray) -> np.ndarray:
    """mapminmax → tanh hidden layer → linear output → inverse mapminmax; x is (…, 4)."""
    xn = (x - net["in_min"]) * (2.0 / (net["in_max"] - net["in_min"])) - 1.0
    y = np.tanh(xn @ net["w1"].T + net["b1"]) @ net["w2"] + net["b2"]
    return (y + 1.0) * (0.5 * (net["out_max"] - net["out_min"])) + net["out_min"]


def bench_nn(args: argparse.Namespace, inverse_csv: Path) -> dict:
    raw = np.loadtxt(inverse_csv, delimiter=",", skiprows=1)
    xs = raw[66060:, :4] if len(raw) > 66060 else raw[:, :4]
    inp = OUT / "nn_inputs.csv"
    np.savetxt(inp, xs, delimiter=",", fmt="%.17e")
    outp = OUT / "nn_rust_out.csv"
    weights = ROOT / "data" / "nn_inverse.json"
    rust = run_json([str(BIN / "mre-peers"), "nn", str(weights), str(inp), str(outp)])
    net = load_net(weights)
    y_rust = np.loadtxt(outp)
    y_np = forward(net, xs)
    diff = float(np.max(np.abs(y_np - y_rust)))
    single = []
    for x in xs[:2000]:
        t0 = time.perf_counter_ns()
        forward(net, x)
        single.append(time.perf_counter_ns() - t0)
    batch = min(
        (lambda t0: (forward(net, xs), time.perf_counter_ns() - t0)[1])(time.perf_counter_ns())
        for _ in range(5)
    ) / len(xs)
    np_res = {"single_ns": pct(single, 0.5), "batch_ns_per_sample": batch, "max_abs_diff_a": diff}
    rows = [
        ["numpy f64", f"{np_res['single_ns']:.0f}", f"{batch:.1f}", "1.0x", "1.0x"],
    ]
    for k in ("f64", "f32"):
        r = rust[k]
        rows.append([
            f"Rust Mlp {k}",
            f"{r['single_ns']:.0f}",
            f"{r['batch_ns_per_sample']:.1f}",
            f"{np_res['single_ns'] / r['single_ns']:.0f}x",
            f"{batch / r['batch_ns_per_sample']:.1f}x",
        ])
    table(
        f"NN 4-50-1 inference, {len(xs)} validation inputs (numpy vs Rust f64 max |diff| "
        f"{diff:.2e} A; f32 vs f64 {rust['f32']['max_abs_diff_to_f64_a']:.2e} A)",
        ["implementation", "single call ns", "batched ns/sample", "single speed-up", "batch speed-up"],
        rows,
    )
    return {"rust": rust, "numpy": np_res, "samples": len(xs)}


# ---------------------------------------------------------------------------------------------
# 3. LM training


def scipy_lm(prefix: Path, max_nfev: int) -> dict:
    """least_squares(method='lm') from the same start; logs the validation MSE at each
    evaluation that lowers the training cost (an accepted LM step), with the time spent in
    the solver (the logging itself is subtracted)."""
    tr = np.loadtxt(f"{prefix}_train.csv", delimiter=",")
    va = np.loadtxt(f"{prefix}_val.csv", delimiter=",")
    p0 = np.array(json.loads(Path(f"{prefix}_init.json").read_text()))
    xt, yt, xv, yv = tr[:, :4], tr[:, 4], va[:, :4], va[:, 4]
    i_n, h_n = 4, 50

    def unpack(p):
        w1 = p[: h_n * i_n].reshape(h_n, i_n)
        b1 = p[h_n * i_n : h_n * i_n + h_n]
        w2 = p[h_n * i_n + h_n : h_n * i_n + 2 * h_n]
        return w1, b1, w2, p[-1]

    def out(p, x):
        w1, b1, w2, b2 = unpack(p)
        return np.tanh(x @ w1.T + b1) @ w2 + b2

    def jac(p):
        w1, b1, w2, _ = unpack(p)
        a = np.tanh(xt @ w1.T + b1)  # (m, H)
        d = (1.0 - a * a) * w2  # d out / d pre-activation
        j = np.empty((len(xt), len(p)))
        j[:, : h_n * i_n] = (d[:, :, None] * xt[:, None, :]).reshape(len(xt), -1)
        j[:, h_n * i_n : h_n * i_n + h_n] = d
        j[:, h_n * i_n + h_n : h_n * i_n + 2 * h_n] = a
        j[:, -1] = 1.0
        return j

    log, best, overhead = [], [np.inf], [0.0]
    t_start = [0.0]

    def fun(p):
        r = out(p, xt) - yt
        t0 = time.perf_counter()
        c = float(r @ r)
        if c < best[0]:
            best[0] = c
            v = out(p, xv) - yv
            log.append((t0 - t_start[0] - overhead[0], float(v @ v) / len(yv), c / len(yt)))
        overhead[0] += time.perf_counter() - t0
        return r

    t_start[0] = time.perf_counter()
    r = least_squares(fun, p0, jac=jac, method="lm", max_nfev=max_nfev, xtol=1e-12, ftol=1e-12, gtol=1e-12)
    total = time.perf_counter() - t_start[0] - overhead[0]
    return {"log": log, "time_s": total, "nfev": int(r.nfev), "njev": int(r.njev or 0), "status": int(r.status)}


def time_to(hist: list[tuple[float, float]], target: float) -> float | None:
    for t, v in hist:
        if v <= target:
            return t
    return None


def bench_lm(args: argparse.Namespace, inverse_csv: Path) -> dict:
    prefix = OUT / "lm"
    runs = {}
    for th in (1, 2):
        runs[th] = run_json([
            str(BIN / "mre-peers"), "train", str(inverse_csv), str(prefix),
            str(args.lm_train), str(args.lm_val), str(args.lm_epochs), str(th),
        ])
    sc = scipy_lm(prefix, args.lm_nfev)
    rust_hist = {th: [(e[1], e[2]) for e in r["history"]] for th, r in runs.items()}
    sc_hist = [(t, v) for t, v, _ in sc["log"]]
    best_r = min(v for _, v in rust_hist[1])
    best_s = min(v for _, v in sc_hist)
    target = max(best_r, best_s)
    t_s = time_to(sc_hist, target)
    rows = []
    for name, hist, total in (
        ("Rust LM, 1 thread", rust_hist[1], runs[1]["time_s"]),
        ("Rust LM, 2 threads", rust_hist[2], runs[2]["time_s"]),
        ("scipy lm (MINPACK)", sc_hist, sc["time_s"]),
    ):
        t = time_to(hist, target)
        best = min(v for _, v in hist)
        rows.append([
            name,
            f"{best:.5f}",
            f"{t:.2f}" if t is not None else "not reached",
            f"{t_s / t:.1f}x" if (t and t_s) else "-",
            f"{total:.2f}",
        ])
    table(
        f"LM training 4-50-1 on {runs[1]['train_rows']} training / {runs[1]['val_rows']} validation "
        f"rows (strided subset of inverse.csv), same start; target validation MSE {target:.5f} "
        f"(normalised; the worse of the two bests); Rust {args.lm_epochs} epochs, scipy "
        f"{sc['nfev']} evaluations / {sc['njev']} Jacobians",
        ["trainer", "best val MSE", "time to target s", "scipy/this", "total s"],
        rows,
    )
    return {"rust": runs, "scipy": {k: v for k, v in sc.items()}, "target": target}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--horizons", type=lambda s: [int(x) for x in s.split(",")], default=[20])
    ap.add_argument("--duration", type=float, default=None, help="seconds of El Centro (default all)")
    ap.add_argument("--repeat", type=int, default=3, help="passes over the QPs for the Rust timing")
    ap.add_argument("--osqp-eps", type=float, default=1e-6)
    ap.add_argument("--lm-train", type=int, default=4000)
    ap.add_argument("--lm-val", type=int, default=1000)
    ap.add_argument("--lm-epochs", type=int, default=100)
    ap.add_argument("--lm-nfev", type=int, default=150)
    ap.add_argument("--skip", default="", help="comma list of qps,nn,lm to skip")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    for b in ("mre-sim", "mre-peers"):
        if not (BIN / b).exists():
            print(f"missing {BIN / b}: build with `cargo build --release -p mre-sim -p mre-benches`", file=sys.stderr)
            return 2
    print(f"numpy {np.__version__}, scipy {scipy.__version__}, osqp {osqp.__version__}, "
          f"{os.cpu_count()} CPUs")
    inverse_csv = OUT / "campaign" / "inverse.csv"
    subprocess.run([str(BIN / "mre-sim"), "campaign", "--out", str(OUT / "campaign"), "--seed", "1"],
                   check=True, stdout=subprocess.DEVNULL)
    skip = set(filter(None, args.skip.split(",")))
    res = {}
    if "qps" not in skip:
        res["qps"] = bench_qps(args)
    if "nn" not in skip:
        res["nn"] = bench_nn(args, inverse_csv)
    if "lm" not in skip:
        res["lm"] = bench_lm(args, inverse_csv)
    if args.json:
        args.json.write_text(json.dumps(res, indent=1, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
