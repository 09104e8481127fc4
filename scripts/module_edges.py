#!/usr/bin/env python3
"""Module pairs of src/ that import each other.

    python3 scripts/module_edges.py [--edges]

Reads every `use` item and every inline `crate::…` / `super::…` path of
src/**/*.rs, resolves it to a module path, and lists, at the top level
(`record` ↔ `replay`) and the second level (`solver::problem` ↔
`solver::uncoupled`), the pairs with an edge each way, with the files that
make each edge. `--edges` also prints every edge. Test modules
(`#[cfg(test)] mod tests`) are skipped: they may reach anywhere. Exit code 1
if a pair is found.
"""

import re
import sys
from collections import defaultdict
from pathlib import Path

SRC = Path(__file__).resolve().parent.parent / "src"


def module_of(path: Path) -> list[str]:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] in ("mod", "lib", "main"):
        parts = parts[:-1]
    return parts


def strip(text: str) -> str:
    """Code without comments, string literals and `#[cfg(test)]` modules."""
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r'r#*"(?:.|\n)*?"#*', '""', text)
    text = re.sub(r'"(?:\\.|[^"\\])*"', '""', text)
    out, i = [], 0
    for m in re.finditer(r"#\[cfg\(test\)\]\s*mod\s+\w+\s*\{", text):
        if m.start() < i:
            continue
        out.append(text[i : m.start()])
        depth, j = 1, m.end()
        while j < len(text) and depth:
            depth += {"{": 1, "}": -1}.get(text[j], 0)
            j += 1
        i = j
    out.append(text[i:])
    return "".join(out)


def expand(tree: str) -> list[str]:
    """`a::{b, c::{d, e}}` → [`a::b`, `a::c::d`, `a::c::e`]."""
    tree = re.sub(r"\s+", "", tree)
    m = re.match(r"^(.*?)\{(.*)\}$", tree)
    if not m:
        return [re.sub(r"\bas\w+$", "", tree)]
    prefix, inner = m.group(1), m.group(2)
    items, depth, cur = [], 0, ""
    for ch in inner:
        if ch == "," and depth == 0:
            items.append(cur)
            cur = ""
            continue
        depth += {"{": 1, "}": -1}.get(ch, 0)
        cur += ch
    items.append(cur)
    return [p for item in items if item for p in expand(prefix + item)]


def resolve(path: str, here: list[str], is_mod_file: bool) -> list[str] | None:
    """Absolute module path (a list) of a `use` path, or None if external."""
    segs = [s for s in path.split("::") if s]
    if not segs:
        return None
    # `super` in a.rs or a/mod.rs both mean a's parent.
    base = list(here)
    if segs[0] == "crate":
        return segs[1:]
    if segs[0] in ("self", "super"):
        while segs and segs[0] in ("self", "super"):
            if segs.pop(0) == "super":
                base = base[:-1]
        return base + segs
    return None


def main() -> int:
    show_edges = "--edges" in sys.argv
    edges: dict[int, dict[tuple[str, str], set[str]]] = {1: defaultdict(set), 2: defaultdict(set)}
    modules = {tuple(module_of(p)) for p in SRC.rglob("*.rs")}
    for file in sorted(SRC.rglob("*.rs")):
        here = module_of(file)
        if file.name == "main.rs":
            continue
        code = strip(file.read_text())
        paths = []
        for m in re.finditer(r"\buse\s+([^;]+);", code):
            paths += expand(m.group(1))
        paths += re.findall(r"\b((?:crate|super)(?:::\w+)+)", code)
        rel = str(file.relative_to(SRC))
        for p in paths:
            target = resolve(p, here, file.name == "mod.rs")
            if not target:
                continue
            # Trim to the longest prefix that is a module (drop item names).
            while target and tuple(target) not in modules:
                target = target[:-1]
            for level in (1, 2):
                a, b = here[:level], target[:level]
                if len(a) < level or len(b) < level or a == b:
                    continue
                if level == 2 and a[0] != b[0]:
                    continue  # across top-level modules: counted at level 1
                edges[level][("::".join(a), "::".join(b))].add(rel)
    found = False
    for level in (1, 2):
        if show_edges:
            print(f"level {level} edges:")
            for (a, b), files in sorted(edges[level].items()):
                print(f"  {a} -> {b}  ({', '.join(sorted(files))})")
        pairs = sorted(
            (a, b) for (a, b) in edges[level] if a < b and (b, a) in edges[level]
        )
        print(f"level {level}: {len(pairs)} pair(s) importing each other")
        for a, b in pairs:
            found = True
            print(f"  {a} <-> {b}")
            print(f"    {a} -> {b}: {', '.join(sorted(edges[level][(a, b)]))}")
            print(f"    {b} -> {a}: {', '.join(sorted(edges[level][(b, a)]))}")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
