#!/usr/bin/env python3
"""Rust functions longer than N lines (issue 13 §4: "no function over about 120 lines").

    python3 scripts/long-functions.py [--max N] [--exclude GLOB]... [PATH ...]

PATH is a file or a folder (searched for *.rs; `target/` is skipped); the default is
`crates`. A function's length is counted from the line of its `fn` to the line of its closing
brace, both included (the doc comment and attributes above it do not count). Closures and
nested functions count inside the function that holds them, and are reported on their own
too when they are long. Strings, raw strings, characters and comments are skipped when the
braces are matched, so a `{` inside a string does not count.

Output: one line per long function, longest first: `LINES path:line name`, then a total.
Exit status 1 when a function is over the limit (0 otherwise), so that CI can run it.
`--exclude` takes a glob matched against the path (e.g. `'*/kernels/*'`, repeat for several),
for the numerical kernels the rule exempts.
"""
import fnmatch
import os
import re
import sys

FN = re.compile(r"\bfn\s+([A-Za-z_][A-Za-z0-9_]*)")


def strip(text):
    """The source with strings, chars and comments replaced by spaces (newlines kept)."""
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
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "r" and re.match(r'r#*"', text[i:i + 260]) and not (
            i and (text[i - 1].isalnum() or text[i - 1] == "_")
        ):
            m = re.match(r'r(#*)"', text[i:])
            close = '"' + m.group(1)
            j = text.find(close, i + len(m.group(0)))
            j = n if j < 0 else j + len(close)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "'":
            # A char literal ('x', '\n', '\u{..}') or a lifetime ('a): only the former is skipped.
            m = re.match(r"'(\\u\{[0-9a-fA-F]+\}|\\.|[^\\'])'", text[i:i + 12])
            if m:
                out.append(" " * len(m.group(0)))
                i += len(m.group(0))
            else:
                out.append(c)
                i += 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    """(name, first line, line count) of every function with a body in a file."""
    with open(path, encoding="utf-8") as f:
        code = strip(f.read())
    line_at = []
    line = 1
    for ch in code:
        line_at.append(line)
        if ch == "\n":
            line += 1
    for m in FN.finditer(code):
        # The body opens at the first `{` at bracket depth 0 after the signature; a `;` first
        # means a declaration without a body (trait method, extern fn).
        depth, j = 0, m.end()
        while j < len(code):
            ch = code[j]
            if ch in "([":
                depth += 1
            if ch in ")]":
                depth -= 1
            if depth == 0 and ch in "{;":
                break
            j += 1
        if j >= len(code) or code[j] == ";":
            continue
        braces, k = 0, j
        while k < len(code):
            if code[k] == "{":
                braces += 1
            elif code[k] == "}":
                braces -= 1
                if braces == 0:
                    break
            k += 1
        k = min(k, len(code) - 1)
        first, last = line_at[m.start()], line_at[k]
        yield m.group(1), first, last - first + 1


def rust_files(paths):
    for p in paths:
        if os.path.isfile(p):
            yield p
            continue
        for root, dirs, files in os.walk(p):
            dirs[:] = sorted(d for d in dirs if d != "target" and not d.startswith("."))
            for f in sorted(files):
                if f.endswith(".rs"):
                    yield os.path.join(root, f)


def main(argv):
    limit, excludes, paths = 120, [], []
    it = iter(argv)
    for a in it:
        if a == "--max":
            limit = int(next(it))
        elif a == "--exclude":
            excludes.append(next(it))
        elif a in ("-h", "--help"):
            print(__doc__)
            return 0
        else:
            paths.append(a)
    rows = []
    for path in rust_files(paths or ["crates"]):
        if any(fnmatch.fnmatch(path, g) for g in excludes):
            continue
        for name, line, count in functions(path):
            if count > limit:
                rows.append((count, f"{path}:{line}", name))
    rows.sort(key=lambda r: (-r[0], r[1]))
    for count, where, name in rows:
        print(f"{count:5} {where} {name}")
    print(f"{len(rows)} function(s) over {limit} lines")
    return 1 if rows else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
