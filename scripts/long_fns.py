#!/usr/bin/env python3
"""Functions of src/ longer than a limit (default 100 lines), longest first.

    python3 scripts/long_fns.py [LIMIT]

A function's length is counted from its `fn` line to its closing brace
(comments, strings and char literals do not count as braces). Test modules
are included: a long test is as hard to read as a long function.
"""

import re
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parent.parent / "src"
FN = re.compile(r"^\s*(?:pub(?:\([^)]*\))?\s+)?(?:const\s+)?(?:unsafe\s+)?fn\s+(\w+)")


def code_only(line: str) -> str:
    """The line without comments, strings and char literals."""
    line = re.sub(r'"(?:\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(?:\\.|[^'\\])'", "''", line)
    return line.split("//", 1)[0]


def functions(path: Path):
    lines = path.read_text().splitlines()
    for i, line in enumerate(lines):
        m = FN.match(line)
        if not m:
            continue
        depth, opened = 0, False
        for j in range(i, len(lines)):
            code = code_only(lines[j])
            if not opened and ";" in code and "{" not in code:
                break  # a declaration without a body (trait item)
            depth += code.count("{") - code.count("}")
            opened = opened or "{" in code
            if opened and depth <= 0:
                yield m.group(1), i + 1, j - i + 1
                break


def main() -> None:
    limit = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    found = [
        (n, str(p.relative_to(SRC.parent)), name, line)
        for p in sorted(SRC.rglob("*.rs"))
        for name, line, n in functions(p)
        if n > limit
    ]
    for n, path, name, line in sorted(found, reverse=True):
        print(f"{n:5}  {name}  {path}:{line}")
    print(f"{len(found)} function(s) over {limit} lines")


if __name__ == "__main__":
    main()
