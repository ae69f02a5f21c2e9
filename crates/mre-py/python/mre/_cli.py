"""``python -m mre``: the main job (the El Centro comparison), printed."""

from __future__ import annotations

from typing import Optional, Sequence

from ._mre import MreError
from .runs import main_comparison


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m mre [--record NAME] [--scale F] [--duration S] [--config FILE]
    [--out DIR]``: the main job, the comparison ``mre-sim compare`` runs (fixed base, passive
    currents, every controller on El Centro), computed by the Rust library through this
    extension; prints its table and, with ``--out``, writes it to ``table.md`` there.
    Returns the exit status."""
    import argparse
    import os
    import sys
    import time

    p = argparse.ArgumentParser(
        prog="python -m mre",
        description="The main job: the El Centro comparison of mre-sim compare, printed.")
    p.add_argument("--record", default=None, help="bundled record name or file (default elcentro)")
    p.add_argument("--scale", type=float, default=None, help="factor on the record (–)")
    p.add_argument("--duration", type=float, default=None, help="seconds to simulate")
    p.add_argument("--config", default=None, help="TOML configuration file")
    p.add_argument("--out", default=None, help="folder for table.md (created if needed)")
    args = p.parse_args(argv)
    t0 = time.perf_counter()
    try:
        cmp = main_comparison(args.record, args.scale, args.duration, args.config)
    except MreError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    print(cmp.table_markdown, end="")
    if args.out is not None:
        os.makedirs(args.out, exist_ok=True)
        with open(os.path.join(args.out, "table.md"), "w", encoding="utf-8") as f:
            f.write(cmp.table_markdown or "")
    print(f"{len(cmp)} runs in {time.perf_counter() - t0:.2f} s")
    return 0
