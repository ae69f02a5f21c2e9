"""A constant-current sweep and a small suite on a local Dask cluster, with figures.

Run from the repository root after `pip install './crates/mre-py[dask,plot,pandas]'`:

    python examples/sweep.py                     # El Centro, whole record: docs/figures/
    python examples/sweep.py --smoke --out /tmp/s  # a few seconds of record (the test runs this)

1. The passive isolator at 0 to 6 A in 0.5 A steps on El Centro (threads): peak and RMS
   top-floor acceleration (J1, J2) and peak stroke (J4) against the current, fixed base as
   the reference line: figure `current_sweep.svg`.
2. A small suite on a `LocalCluster` of two worker processes: two records × two PGA levels ×
   (fixed base, best constant current of part 1, mpc-nn, lqr-inverse); the same table as without the
   cluster (checked here); J1 per configuration: `suite_j1.svg`. The table goes to
   `suite.csv`.
3. The time histories of mpc-nn on El Centro: `run_mpc_nn.png` (SimulationResult.plot),
   and the fixed base, the best constant current and three controllers side by side:
   `compare.png` (Comparison.plot; a diverged run is hatched, the axes go logarithmic).
"""

import argparse
import os
import pathlib
import time

os.environ.setdefault("MPLBACKEND", "Agg")  # no display needed

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

import mre  # noqa: E402

# Regenerated figures are byte-identical (no date, fixed element ids).
plt.rcParams["svg.hashsalt"] = "mre"
SVG = {"metadata": {"Date": None}}


def current_sweep(duration, out):
    currents = np.arange(0.0, 6.0 + 1e-9, 0.5)
    variants = {f"passive-{i:.1f}A": {"controller": "passive", "current_a": float(i)}
                for i in currents}
    t0 = time.perf_counter()
    df = mre.sweep(records=["elcentro"], controllers=["fixed-base"], variants=variants,
                   duration=duration)
    print(f"current sweep: {len(df)} runs in {time.perf_counter() - t0:.2f} s (threads)")
    fixed = df[df["configuration"] == "fixed-base"].iloc[0]
    sw = df[df["controller"] == "passive"]
    fig, (ax_a, ax_x) = plt.subplots(2, 1, sharex=True, figsize=(7, 5.5))
    ax_a.plot(currents, sw["J1_peak_accel_mps2"], "o-", label="peak (J1)")
    ax_a.plot(currents, sw["J2_rms_accel_mps2"], "s--", label="RMS (J2)")
    ax_a.axhline(fixed["J1_peak_accel_mps2"], color="0.4", ls=":", label="fixed base, peak")
    ax_a.set_ylabel("floor accel., max over floors\n(m/s²)")
    ax_a.set_yscale("log")
    ax_a.legend(fontsize="small")
    ax_x.plot(currents, sw["J4_peak_stroke_mm"], "o-", color="tab:red", label="peak stroke (J4)")
    ax_x.set_ylabel("isolator stroke (mm)")
    ax_x.set_xlabel("constant coil current (A)")
    ax_x.legend(fontsize="small")
    for ax in (ax_a, ax_x):
        ax.grid(True, lw=0.3, alpha=0.5)
    fig.suptitle("Passive isolator on El Centro 1940: constant-current sweep")
    fig.tight_layout()
    fig.savefig(out / "current_sweep.svg", **SVG)
    plt.close(fig)
    best = sw.loc[sw["J1_peak_accel_mps2"].idxmin()]
    return float(currents[list(sw.index).index(best.name)])


def small_suite(duration, best_a, out):
    from distributed import Client, LocalCluster

    spec = dict(records=["elcentro", "corralitos-000"], levels=[0.1, 0.3],
                controllers=["fixed-base", "mpc-nn", "lqr-inverse"],
                variants={f"passive-{best_a:.1f}A": {"controller": "passive",
                                                     "current_a": best_a}},
                duration=duration)
    t0 = time.perf_counter()
    local = mre.sweep(**spec)
    t_local = time.perf_counter() - t0
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None, silence_logs=40) as cluster, Client(cluster) as c:
        t0 = time.perf_counter()
        on_dask = mre.sweep(**spec, client=c)
        t_dask = time.perf_counter() - t0
    pd.testing.assert_frame_equal(local, on_dask)  # where the runs went changes nothing
    print(f"suite: {len(local)} runs, threads {t_local:.2f} s, LocalCluster(2) {t_dask:.2f} s; "
          "identical tables")
    local.to_csv(out / "suite.csv", index=False)
    pivot = local.pivot_table(index=["record", "level_g"], columns="configuration",
                              values="J1_peak_accel_mps2", sort=False)
    fig, ax = plt.subplots(figsize=(8, 4))
    pivot.plot.bar(ax=ax, rot=0, width=0.8)
    ax.set_ylabel("J1: peak floor accel. (m/s²)")
    ax.set_xlabel("record, target PGA (g)")
    ax.set_yscale("log")
    ax.grid(True, axis="y", lw=0.3, alpha=0.5)
    ax.legend(fontsize="small", ncol=2, title="configuration")
    fig.tight_layout()
    fig.savefig(out / "suite_j1.svg", **SVG)
    plt.close(fig)
    print(pivot.to_string(float_format=lambda v: f"{v:.3g}"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/figures", help="folder for the figures and suite.csv")
    ap.add_argument("--duration", type=float, default=None, help="seconds of each record")
    ap.add_argument("--smoke", action="store_true", help="3 s of record: a quick check")
    args = ap.parse_args()
    duration = 3.0 if args.smoke else args.duration
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    best = current_sweep(duration, out)
    print(f"best constant current (lowest J1): {best:.1f} A")
    small_suite(duration, best, out)
    r = mre.simulate("elcentro", controller="mpc-nn", duration=duration or 20.0)
    fig, _ = r.plot()
    fig.savefig(out / "run_mpc_nn.png", dpi=80)
    plt.close(fig)
    cmp = mre.compare("elcentro", {
        "fixed-base": {"controller": "fixed-base"},
        f"passive-{best:.1f}A": {"controller": "passive", "current_a": best},
        "mpc-nn": {"controller": "mpc-nn"}, "lqr-inverse": {"controller": "lqr-inverse"},
        "on-off": {"controller": "on-off"},
    }, duration=duration)
    fig, _ = cmp.plot()
    fig.savefig(out / "compare.png", dpi=70)
    plt.close(fig)
    print(f"wrote {out}/current_sweep.svg, suite_j1.svg, run_mpc_nn.png, compare.png, suite.csv")


if __name__ == "__main__":
    main()
