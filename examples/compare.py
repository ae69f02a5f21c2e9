"""Every controller against the fixed base on El Centro 1940, with a figure.

Run from the repository root after `pip install ./crates/mre-py` (plus pandas, matplotlib):

    python examples/compare.py                   # whole record, out/compare.png
    python examples/compare.py --duration 20 --scale 0.5 --out fig.png

Prints the peak-response table (one row per configuration, reductions against the fixed base)
and saves a figure: peak absolute floor accelerations per configuration, and the top-floor
acceleration against time for the fixed base and the configuration with the lowest peak.
"""

import argparse
import os
import pathlib

os.environ.setdefault("MPLBACKEND", "Agg")  # no display needed

import matplotlib.pyplot as plt  # noqa: E402

import mre  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--record", default="elcentro",
                    help="elcentro, elcentro-chopra, or a .AT2/.csv path")
    ap.add_argument("--scale", type=float, default=1.0, help="factor on the record (-)")
    ap.add_argument("--duration", type=float, default=None, help="seconds to simulate")
    ap.add_argument("--controllers", nargs="*", default=None,
                    help=f"default: all of {mre.controllers()}")
    ap.add_argument("--out", default="out/compare.png", help="figure path")
    args = ap.parse_args()

    names = args.controllers or mre.controllers()
    if mre.FIXED_BASE not in names:  # the reference of the reductions
        names = [mre.FIXED_BASE, *names]
    table = mre.compare(args.record, names, scale=args.scale, duration=args.duration)
    df = table.to_pandas()  # the table.csv layout of `mre-sim compare`
    cols = ["a1_peak_mps2", "a2_peak_mps2", "a3_peak_mps2", "x3_peak_m", "stroke_peak_m",
            "current_peak_a", "a3_peak_reduction_pct", "x3_peak_reduction_pct", "diverged_at_s"]
    print(df[cols].to_string(float_format=lambda v: f"{v:.4g}"))

    fig, (ax_bar, ax_t) = plt.subplots(2, 1, figsize=(9, 7))
    values = [table[n]["peak_abs_accel_mps2"] for n in names]
    width = 0.8 / len(names)
    for j, (name, v) in enumerate(zip(names, values)):
        xs = [i + (j - (len(names) - 1) / 2) * width for i in range(len(v))]
        ax_bar.bar(xs, v, width, label=name)
    ax_bar.set_xticks(range(len(values[0])), [f"floor {i + 1}" for i in range(len(values[0]))])
    ax_bar.set_ylabel("peak |a| (m/s², log scale)")
    ax_bar.set_yscale("log")
    ax_bar.legend(fontsize="small", ncol=2)
    # Time histories: the fixed base and the configuration with the lowest top-floor peak.
    best = min((n for n in names if n != mre.FIXED_BASE),
               key=lambda n: table[n]["peak_abs_accel_mps2"][-1], default=None)
    for name in [mre.FIXED_BASE] + ([best] if best else []):
        r = mre.simulate(args.record, controller=name, scale=args.scale, duration=args.duration)
        ax_t.plot(r.time, r.acceleration[:, -1], lw=0.6, label=name)
    ax_t.set_xlabel("time (s)")
    ax_t.set_ylabel("top-floor a (m/s²)")
    ax_t.legend(fontsize="small")
    fig.suptitle(f"{args.record} ×{args.scale}")
    fig.tight_layout()
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
