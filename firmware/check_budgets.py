#!/usr/bin/env python3
"""Checks the firmware budgets (firmware/budgets.toml) against a run.

usage: check_budgets.py BUDGETS PART ELF OUT [PART ELF OUT ...]

PART names a table of BUDGETS (demo, controller, nmpc_demo, nmpc_controller); ELF is its
binary and OUT what it printed. Flash and static RAM come from the ELF sections
(arm-none-eabi-size -A); stack peaks and instruction counts from the key=value lines the
binaries print over semihosting. Prints a table of measured value and limit; exits 1 if any
budget is exceeded or a value is missing.

Tables under `[targets.PART]` are the issue's targets, not regression budgets: each is
printed with its verdict (met / MISSED) and the missed ones are listed at the end as a
separate, named check; they do not fail the run (the regression budget of the same PART
does). A part in BUDGETS that is not on the command line fails as missing.
"""
import subprocess
import sys
import tomllib


def sections(elf):
    out = subprocess.run(["arm-none-eabi-size", "-A", elf], check=True, capture_output=True, text=True).stdout
    sizes = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            sizes[parts[0]] = int(parts[1])
    return sizes


def printed(path):
    vals = {}
    with open(path) as f:
        for tok in f.read().split():
            if "=" in tok:
                k, v = tok.split("=", 1)
                vals[k] = v
    return vals


def measured(elf, out):
    s = sections(elf)
    p = printed(out)
    m = {
        "flash_bytes": sum(s.get(k, 0) for k in (".vector_table", ".text", ".rodata", ".data")),
        "static_ram_bytes": sum(s.get(k, 0) for k in (".data", ".bss", ".uninit")),
    }
    for k, v in p.items():
        if v.isdigit():
            m[k] = int(v)
    return m


def with_ram_total(m):
    """The RAM a part needs: static RAM plus the larger stack peak (construction and steps do
    not overlap)."""
    peaks = [m[k] for k in ("stack_peak_init_bytes", "stack_peak_step_bytes", "stack_peak_bytes") if k in m]
    if "static_ram_bytes" in m and peaks:
        m["ram_total_bytes"] = m["static_ram_bytes"] + max(peaks)
    return m


def check(title, table, runs, missing_fails):
    """Prints one row per limit; returns the names that are over (or missing)."""
    over = []
    for part, limits in table.items():
        for key, limit in limits.items():
            got = runs.get(part, {}).get(key)
            name = part + "." + key
            if got is None:
                verdict = "MISSING"
                over.append(name)
                got = "-"
            elif got > limit:
                verdict = "OVER BUDGET" if missing_fails else "MISSED"
                over.append(f"{name} ({got} > {limit}, x{got / limit:.2f})")
            else:
                verdict = "ok" if missing_fails else "met"
            print(f"{title + name:<52}{got:>12}{limit:>12}  {verdict}")
    return over


def main():
    args = sys.argv[2:]
    if len(sys.argv) < 5 or len(args) % 3:
        sys.exit(__doc__)
    budgets = tomllib.load(open(sys.argv[1], "rb"))
    targets = budgets.pop("targets", {})
    runs = {args[i]: with_ram_total(measured(args[i + 1], args[i + 2])) for i in range(0, len(args), 3)}
    print(f"{'budget':<52}{'measured':>12}{'limit':>12}  verdict")
    failed = check("", budgets, runs, True)
    missed = check("target ", targets, runs, False)
    if missed:
        print(f"issue targets missed ({len(missed)}, reported, not a regression):")
        for m in missed:
            print(f"  MISSED {m}")
    if failed:
        print(f"!!! {len(failed)} firmware budget(s) exceeded or not measured: {', '.join(failed)}")
        sys.exit(1)
    print("all firmware budgets met")


if __name__ == "__main__":
    main()
