#!/usr/bin/env python3
"""Finds development history in source comments and doc headings.

Code and docs describe the design as it is; history lives in commit messages. Flagged:
  - in sources (*.h, *.cpp, *.py, *.sh, *.cmake, CMakeLists.txt, *.in): "issue N", "issue #N",
    "session N", "round N", "(#N)", and "Measured" (evidence belongs in docs/, not in code);
  - in docs (*.md) headings: the same words, and headings that number phases like "4b." or "6c".

    scripts/lint_history.py [ROOT]     (default: the repository root; exit status 1 when found)
"""
import os
import re
import sys

SOURCE_EXT = (".h", ".cpp", ".py", ".sh", ".cmake", ".in", ".pyi")
SKIP_DIRS = {".git", "build", ".tools", "node_modules", "__pycache__"}
WORDS = re.compile(r"\b(issues?\s*#?\d+|sessions?\s*\d+|rounds?\s*\d+ of work|round\s+\d+\b)|\(#\d+\)", re.I)
MEASURED = re.compile(r"\bMeasured\b")
PHASE_NUMBER = re.compile(r"^#+\s.*\b\d+[a-d]\b")


def check(root):
    found = []
    for d, dirs, files in os.walk(root):
        dirs[:] = sorted(x for x in dirs if x not in SKIP_DIRS and not x.startswith("build"))
        for f in sorted(files):
            p = os.path.join(d, f)
            rel = os.path.relpath(p, root)
            if rel == os.path.join("scripts", "lint_history.py"):
                continue
            is_doc = f.endswith(".md")
            if not (is_doc or f.endswith(SOURCE_EXT) or f == "CMakeLists.txt"):
                continue
            try:
                lines = open(p, encoding="utf-8", errors="replace").read().split("\n")
            except OSError:
                continue
            for i, line in enumerate(lines, 1):
                if is_doc:
                    if not line.startswith("#"):
                        continue
                    if WORDS.search(line) or PHASE_NUMBER.search(line):
                        found.append(f"{rel}:{i}: {line.strip()}")
                elif WORDS.search(line) or MEASURED.search(line):
                    found.append(f"{rel}:{i}: {line.strip()}")
    return found


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    found = check(os.path.abspath(root))
    for x in found:
        print(x)
    if found:
        print(f"{len(found)} line(s) record development history (scripts/lint_history.py)", file=sys.stderr)
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
