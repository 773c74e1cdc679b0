#!/usr/bin/env python3
"""The longest Rust functions of a tree, by lines from `fn` to its closing brace.

Usage: scripts/longest_fns.py [--most N] [--tests] [DIR or FILE ...]   (default: crates, 25 rows)

A reading aid, not a parser: it finds lines whose code starts a function
(`fn name`, after `pub`, `async`, `const`, `unsafe`, `extern` ...), then
matches braces from there, skipping string and char literals and comments,
and counts the lines up to the matching `}`. Functions inside `#[cfg(test)]`
modules and files under `tests/`, `benches/` or `examples/` are left out
unless `--tests` is given. Declarations without a body (`fn f();`) are
skipped. Prints `lines  path:line  name`, longest first.
"""

import os
import re
import sys

FN_START = re.compile(r"^\s*(?:pub(?:\([^)]*\))?\s+)?(?:(?:const|async|unsafe|extern\s+\"[^\"]*\"|default)\s+)*fn\s+(\w+)")


def code_chars(text):
    """Yields (index, char) of `text` outside comments, strings and char literals."""
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        if text.startswith("/*", i):
            depth, i = 1, i + 2
            while i < n and depth:
                if text.startswith("/*", i):
                    depth, i = depth + 1, i + 2
                elif text.startswith("*/", i):
                    depth, i = depth - 1, i + 2
                else:
                    i += 1
            continue
        raw = re.match(r'b?r(#*)"', text[i : i + 260]) if c in "br" and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")) else None
        if raw:
            end = '"' + raw.group(1)
            j = text.find(end, i + raw.end())
            i = n if j < 0 else j + len(end)
            continue
        if c == '"':
            i += 1
            while i < n and text[i] != '"':
                i += 2 if text[i] == "\\" else 1
            i += 1
            continue
        if c == "'":
            lit = re.match(r"'(?:\\(?:x[0-9a-fA-F]{2}|u\{[0-9a-fA-F]+\}|.)|[^\\'])'", text[i : i + 12])
            if lit:
                i += lit.end()
                continue
        yield i, c
        i += 1


def functions(path):
    """(lines, start line, name) of each function with a body in the file at `path`."""
    with open(path, encoding="utf-8", errors="replace") as f:
        text = f.read()
    line_starts = [0]
    for m in re.finditer("\n", text):
        line_starts.append(m.end())
    # Brace depth per code character, computed once.
    opens = []  # stack of indices of `{`
    match = {}
    test_mod_ranges = []
    for i, c in code_chars(text):
        if c == "{":
            opens.append(i)
        elif c == "}" and opens:
            match[opens.pop()] = i
    for m in re.finditer(r"#\[cfg\(test\)\]\s*(?:pub\s+)?mod\s+\w+\s*\{", text):
        start = m.end() - 1
        if start in match:
            test_mod_ranges.append((start, match[start]))
    out = []
    import bisect

    for line_no, start in enumerate(line_starts, 1):
        end_of_line = text.find("\n", start)
        line = text[start : end_of_line if end_of_line >= 0 else len(text)]
        m = FN_START.match(line)
        if not m or line.lstrip().startswith("//"):
            continue
        # The body's `{`: the first `{` at the signature's level that comes
        # before any `;` ending a declaration.
        body = None
        j = start + m.end()
        depth_paren = 0
        for k, c in code_chars(text[j:]):
            if c in "([<":
                depth_paren += 1 if c != "<" else 0
            if c in ")]":
                depth_paren -= 1
            if c == ";" and depth_paren <= 0:
                break
            if c == "{" and depth_paren <= 0:
                body = j + k
                break
        if body is None or body not in match:
            continue
        if any(a < body < b for a, b in test_mod_ranges):
            continue
        end_line = bisect.bisect_right(line_starts, match[body])
        out.append((end_line - line_no + 1, line_no, m.group(1)))
    return out


def main(argv):
    most, tests, dirs = 25, False, []
    args = iter(argv)
    for a in args:
        if a == "--most":
            most = int(next(args))
        elif a == "--tests":
            tests = True
        else:
            dirs.append(a)
    rows = []
    for top in dirs or ["crates"]:
        if os.path.isfile(top):
            rows += [(n, top, line, fn) for n, line, fn in functions(top)]
            continue
        for root, subdirs, files in os.walk(top):
            subdirs[:] = [d for d in subdirs if d != "target" and (tests or d not in ("tests", "benches", "examples"))]
            for name in files:
                if name.endswith(".rs"):
                    path = os.path.join(root, name)
                    rows += [(n, path, line, fn) for n, line, fn in functions(path)]
    rows.sort(key=lambda r: (-r[0], r[1], r[2]))
    for n, path, line, fn in rows[:most]:
        print(f"{n:5}  {path}:{line}  {fn}")


if __name__ == "__main__":
    main(sys.argv[1:])
