#!/usr/bin/env python3
"""Checks the firmware budgets (firmware/budgets.toml) against a run.

usage: check_budgets.py BUDGETS DEMO_ELF DEMO_OUT CONTROLLER_ELF CONTROLLER_OUT

Flash and static RAM come from the ELF sections (arm-none-eabi-size -A); stack peaks and
instruction counts from the key=value lines the binaries print over semihosting. Prints a
table of measured value and limit; exits 1 if any budget is exceeded or a value is missing.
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


def main():
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    budgets = tomllib.load(open(sys.argv[1], "rb"))
    runs = {"demo": measured(sys.argv[2], sys.argv[3]), "controller": measured(sys.argv[4], sys.argv[5])}
    c = runs["controller"]
    if {"static_ram_bytes", "stack_peak_init_bytes", "stack_peak_step_bytes"} <= c.keys():
        c["ram_total_bytes"] = c["static_ram_bytes"] + max(c["stack_peak_init_bytes"], c["stack_peak_step_bytes"])
    failed = 0
    print(f"{'budget':<44}{'measured':>12}{'limit':>12}  verdict")
    for part, limits in budgets.items():
        for key, limit in limits.items():
            got = runs[part].get(key)
            if got is None:
                verdict, failed = "MISSING", failed + 1
                got = "-"
            elif got > limit:
                verdict, failed = "OVER BUDGET", failed + 1
            else:
                verdict = "ok"
            print(f"{part + '.' + key:<44}{got:>12}{limit:>12}  {verdict}")
    if failed:
        print(f"!!! {failed} firmware budget(s) exceeded or not measured")
        sys.exit(1)
    print("all firmware budgets met")


if __name__ == "__main__":
    main()
