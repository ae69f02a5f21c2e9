#!/usr/bin/env python3
"""Module circles: no module may import one that imports it back (issue 20 §1).

For every Rust crate of the repository (a folder with `Cargo.toml` and `src/lib.rs` or
`src/main.rs`) and for every Python package (a folder with `__init__.py` under a `python/`
folder), builds the import graph between sibling modules and reports every strongly connected
component of more than one module, with one file:line per edge of the circle.

Rust: at each level (the crate root, then each folder module) the nodes are the child modules,
each standing for its whole subtree; an edge A -> B is any path `crate::…`, `super::…` or
`self::…` written in A's files (code, not comments) that resolves into B. The parent
(`lib.rs`, `main.rs`, `mod.rs`) is the level's table of contents and is not a node: children
may use its items and it may declare and re-export them.

Python: the nodes are the package's modules, `__init__` included (`from . import name`
reaches `__init__` unless `name` is a submodule). Imports inside functions count: a lazy
import hides a circle, it does not remove it.

Usage: module_cycles.py [ROOT]   (default: the current folder). Exit status 1 on a circle.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

SKIP_DIRS = {"target", ".git", "node_modules", "fuzz/target"}

# --------------------------------------------------------------------------------------- Rust


def strip_rust(text: str) -> str:
    """The text with comments and string literals blanked (line numbers kept)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            i = j
        elif text.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif c == '"' or (c == "r" and re.match(r'r#*"', text[i:i + 10]) and
                          (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_"))):
            if c == "r":
                m = re.match(r'r(#*)"', text[i:])
                end = '"' + m.group(1)
                j = text.find(end, i + m.end())
                j = n if j < 0 else j + len(end)
            else:
                j = i + 1
                while j < n and text[j] != '"':
                    j += 2 if text[j] == "\\" else 1
                j += 1
            out.append('""' + "\n" * text.count("\n", i, j))
            i = j
        elif c == "'" and re.match(r"'(\\.|[^\\'])'", text[i:i + 4]):
            m = re.match(r"'(\\.|[^\\'])'", text[i:i + 4])
            out.append("' '")
            i += m.end()
        else:
            out.append(c)
            i += 1
    return "".join(out)


def expand_use_tree(tree: str) -> list[str]:
    """`a::{b, c::{d, e}}` -> [`a::b`, `a::c::d`, `a::c::e`] (renames and globs dropped)."""
    tree = re.sub(r"\s+as\s+[A-Za-z_][A-Za-z0-9_]*", "", tree)
    tree = re.sub(r"\s+", "", tree)

    def parse(s: str, prefix: str) -> list[str]:
        paths = []
        depth, start = 0, 0
        parts = []
        for k, ch in enumerate(s):
            if ch == "{":
                depth += 1
            elif ch == "}":
                depth -= 1
            elif ch == "," and depth == 0:
                parts.append(s[start:k])
                start = k + 1
        parts.append(s[start:])
        for p in parts:
            if not p:
                continue
            if "{" in p:
                head, rest = p.split("{", 1)
                inner = rest[: rest.rfind("}")]
                paths += parse(inner, prefix + head)
            else:
                paths.append(prefix + p)
        return paths

    return parse(tree, "")


def rust_module_of(src: Path, file: Path) -> tuple[str, ...]:
    rel = file.relative_to(src).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] in ("mod", "lib", "main") and (len(parts) > 1 or parts[-1] != "mod"):
        parts = parts[:-1]
    return tuple(parts)


def rust_refs(src: Path, file: Path, modules: set[tuple[str, ...]]):
    """Yields (line, module path) for every crate-internal path the file names."""
    here = rust_module_of(src, file)
    is_dir_module = file.name in ("mod.rs", "lib.rs", "main.rs")
    raw = file.read_text(encoding="utf-8")
    text = strip_rust(raw)
    # Inline `mod name {` blocks (tests): inside them `super` is the file's own module.
    inline = [m.start() for m in re.finditer(r"\bmod\s+\w+\s*\{", text)]
    first_inline = min(inline) if inline else len(text)

    def resolve(path: str, pos: int):
        segs = [s for s in path.split("::") if s]
        if not segs:
            return None
        base: list[str]
        if segs[0] == "crate":
            base, segs = [], segs[1:]
        elif segs[0] in ("super", "self"):
            base = list(here)
            inline_block = pos >= first_inline
            # `self` in a file module is the module; `super` goes one up (not inside an inline
            # block, where the first `super` is the file module itself).
            first = True
            while segs and segs[0] in ("super", "self"):
                if segs[0] == "super" and not (first and inline_block):
                    base = base[:-1] if base else base
                segs = segs[1:]
                first = False
        else:
            return None
        best = tuple(base)
        cur = list(base)
        for s in segs:
            cur.append(s)
            if tuple(cur) in modules:
                best = tuple(cur)
            else:
                break
        return best

    def line_of(pos: int) -> int:
        return text.count("\n", 0, pos) + 1

    seen_spans = []
    for m in re.finditer(r"\buse\s+((?:crate|super|self)\s*::[^;]*);", text):
        seen_spans.append((m.start(), m.end()))
        for p in expand_use_tree(m.group(1)):
            r = resolve(p, m.start())
            if r is not None:
                yield line_of(m.start()), r
    for m in re.finditer(r"\b(?:crate|super|self)(?:\s*::\s*[A-Za-z_][A-Za-z0-9_]*)+", text):
        if any(a <= m.start() < b for a, b in seen_spans):
            continue
        r = resolve(m.group(0), m.start())
        if r is not None:
            yield line_of(m.start()), r
    _ = is_dir_module


def rust_crate_graphs(crate: Path):
    src = crate / "src"
    files = sorted(p for p in src.rglob("*.rs"))
    modules = {rust_module_of(src, f) for f in files}
    # Folder modules whose mod.rs is missing (2018-style `a.rs` + `a/`): already covered.
    refs = {f: list(rust_refs(src, f, modules)) for f in files}
    levels = {m for m in modules if any(len(o) == len(m) + 1 and o[: len(m)] == m for o in modules)}
    for level in sorted(levels):
        d = len(level)
        children = sorted({m[d] for m in modules if len(m) > d and m[:d] == level})
        edges: dict[tuple[str, str], tuple[Path, int]] = {}
        for f, rs in refs.items():
            fm = rust_module_of(src, f)
            if len(fm) <= d or fm[:d] != level:
                continue  # the level's own table of contents, or outside it
            a = fm[d]
            for line, r in rs:
                if len(r) <= d or r[:d] != level:
                    continue
                b = r[d]
                if b != a and (a, b) not in edges:
                    edges[(a, b)] = (f, line)
        name = crate.name + ("::" + "::".join(level) if level else "")
        yield name, children, edges


# ------------------------------------------------------------------------------------- Python


def python_package_graph(pkg: Path):
    files = sorted(pkg.glob("*.py"))
    mods = {f.stem for f in files}
    edges: dict[tuple[str, str], tuple[Path, int]] = {}
    name = pkg.name
    for f in files:
        a = f.stem
        lines = f.read_text(encoding="utf-8").splitlines()
        for no, line in enumerate(lines, 1):
            s = line.split("#", 1)[0].strip()
            k = no
            while s.startswith("from ") and "(" in s and ")" not in s and k < len(lines):
                s += " " + lines[k].split("#", 1)[0].strip()  # a parenthesised name list
                k += 1
            targets = []
            m = re.match(r"from\s+(\.+|" + re.escape(name) + r"\b)([\w.]*)\s+import\s+(.*)", s)
            if m:
                dots, sub, names = m.groups()
                sub = sub.lstrip(".")
                if dots.startswith(".") and len(dots) > 1:
                    continue  # outside the package
                if sub:
                    targets.append(sub.split(".")[0])
                else:
                    for nm in names.strip("()").split(","):
                        nm = nm.strip().split(" ")[0]
                        if not nm:
                            continue
                        targets.append(nm if nm in mods and nm != "__init__" else "__init__")
            m = re.match(r"import\s+" + re.escape(name) + r"(?:\.(\w+))?", s)
            if m:
                targets.append(m.group(1) or "__init__")
            for b in targets:
                if b in mods and b != a and (a, b) not in edges:
                    edges[(a, b)] = (f, no)
    return f"python {name}", sorted(mods), edges


# ------------------------------------------------------------------------------------ circles


def circles(nodes, edges):
    """Strongly connected components of more than one node (Tarjan)."""
    adj = {n: sorted(b for (a, b) in edges if a == n) for n in nodes}
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in adj.get(v, []):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in nodes:
        if v not in index:
            visit(v)
    return out


def one_cycle(comp, edges):
    """A shortest closed walk through the component's first node (for the message)."""
    start = comp[0]
    inside = set(comp)
    prev = {start: None}
    queue = [start]
    while queue:
        v = queue.pop(0)
        for (a, b) in sorted(edges):
            if a != v or b not in inside:
                continue
            if b == start:
                path = [v]
                while prev[path[-1]] is not None:
                    path.append(prev[path[-1]])
                return list(reversed(path)) + [start]
            if b not in prev:
                prev[b] = v
                queue.append(b)
    return comp


def main() -> int:
    root = Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    graphs = []
    for toml in sorted(root.rglob("Cargo.toml")):
        crate = toml.parent
        if any(part in SKIP_DIRS for part in crate.relative_to(root).parts):
            continue
        if (crate / "src" / "lib.rs").exists() or (crate / "src" / "main.rs").exists():
            graphs += list(rust_crate_graphs(crate))
    for init in sorted(root.rglob("python/*/__init__.py")):
        if any(part in SKIP_DIRS for part in init.relative_to(root).parts):
            continue
        graphs.append(python_package_graph(init.parent))
    bad = 0
    for name, nodes, edges in graphs:
        for comp in circles(nodes, edges):
            bad += 1
            cyc = one_cycle(comp, edges)
            print(f"circle in {name}: {' -> '.join(cyc)}  (component: {', '.join(comp)})")
            for a, b in zip(cyc, cyc[1:]):
                f, line = edges[(a, b)]
                print(f"    {a} -> {b}: {f.relative_to(root)}:{line}")
    checked = len(graphs)
    if bad:
        print(f"module circles: {bad} in {checked} module levels")
        return 1
    print(f"module circles: none in {checked} module levels (Rust crates and Python packages)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
