#!/usr/bin/env python3
"""Lists functions longer than a line limit in C++ sources (default 150 lines).

A function is a brace block opened at namespace or class scope after a ')' (optionally followed
by const, noexcept, override, a trailing return type or a constructor's initializer list); its
length counts the lines from its signature's first line to its closing brace. Comments, strings
and preprocessor lines are skipped when braces are counted. Exit status 1 when one is found.

    scripts/long_functions.py [--max N] PATH...   (folders are searched for *.h, *.cpp)
"""
import argparse
import os
import re
import sys


def strip_code(text):
    """Replaces comments and string/char literals with spaces, keeping newlines."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == 'R' and text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            if m:
                end = text.find(")" + m.group(1) + '"', i)
                end = n if end < 0 else end + len(m.group(1)) + 2
                out.append(re.sub(r"[^\n]", " ", text[i:end]))
                i = end
            else:
                out.append(c)
                i += 1
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        else:
            out.append(c)
            i += 1
    lines = "".join(out).split("\n")
    return "\n".join("" if l.lstrip().startswith("#") else l for l in lines)


HEAD = re.compile(r"\)\s*(const|noexcept|override|final|mutable|->[^{;]*|:[^;{}]*(\{[^{}]*\}[^;{}]*)*|\s)*$", re.S)


def functions(path, limit):
    text = strip_code(open(path, encoding="utf-8", errors="replace").read())
    found = []
    stack = []  # (kind, start_offset)
    scope_start = 0
    for i, c in enumerate(text):
        if c == "{":
            in_function = any(k == "fn" for k, _ in stack)
            before = text[scope_start:i]
            kind = "block"
            if not in_function:
                tail = before[-2000:]
                if HEAD.search(tail) and not re.search(r"\b(namespace|class|struct|enum|union)\b[^;{}()]*$", tail):
                    kind = "fn"
                    # start line: the line of the signature (first line after the last ; } { before it)
                    k = max(before.rfind(";"), before.rfind("}"), before.rfind("{"))
                    start = scope_start + k + 1
                    while start < i and text[start] in " \t\n":
                        start += 1
                    stack.append((kind, start))
                    scope_start = i + 1
                    continue
            stack.append((kind, i))
            scope_start = i + 1
        elif c == "}":
            if stack:
                kind, start = stack.pop()
                if kind == "fn":
                    l0 = text.count("\n", 0, start) + 1
                    l1 = text.count("\n", 0, i) + 1
                    if l1 - l0 + 1 > limit:
                        sig = text[start:start + 120].split("(")[0].split()
                        found.append((l1 - l0 + 1, l0, sig[-1] if sig else "?"))
            scope_start = i + 1
        elif c == ";":
            scope_start = i + 1
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--max", type=int, default=150)
    ap.add_argument("paths", nargs="+")
    a = ap.parse_args()
    files = []
    for p in a.paths:
        if os.path.isdir(p):
            for root, _, names in os.walk(p):
                files += [os.path.join(root, f) for f in sorted(names) if f.endswith((".h", ".cpp"))]
        else:
            files.append(p)
    bad = 0
    for f in sorted(files):
        for length, line, name in functions(f, a.max):
            print(f"{f}:{line}: {name}: {length} lines (limit {a.max})")
            bad += 1
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
