#!/usr/bin/env python3
"""Checks the layering of the libraries through their #include lines.

    core/    may include core/ only
    remesh/  may include core/ and remesh/
    subdiv/  may include core/ and subdiv/
    fit/     may include core/, subdiv/ and fit/
    remesh/  may also include fit/ (the pipeline's last stage, remesh/pipeline.cpp)
    export/  may include core/, subdiv/ and export/
    testing/ may include core/ and testing/

tools/, python/, tests/ and bench/ sit above all of them. Exit status 1 on a violation.

    scripts/lint_layers.py [ROOT]
"""
import os
import re
import sys

ALLOWED = {
    "core": {"core"},
    "remesh": {"core", "remesh", "fit"},
    "subdiv": {"core", "subdiv"},
    "fit": {"core", "subdiv", "fit"},
    "export": {"core", "subdiv", "export"},
    "testing": {"core", "testing"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([a-z_]+)/')


def main():
    root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
    bad = 0
    for layer, allowed in ALLOWED.items():
        for d, _, files in os.walk(os.path.join(root, layer)):
            for f in sorted(files):
                if not f.endswith((".h", ".cpp")):
                    continue
                p = os.path.join(d, f)
                for i, line in enumerate(open(p, encoding="utf-8", errors="replace"), 1):
                    m = INCLUDE.match(line)
                    if m and m.group(1) in ALLOWED and m.group(1) not in allowed:
                        print(f"{os.path.relpath(p, root)}:{i}: {layer}/ includes {m.group(1)}/: {line.strip()}")
                        bad += 1
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
