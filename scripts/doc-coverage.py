#!/usr/bin/env python3
"""Rustdoc coverage of the nullspace library: every public item, whether it has docs and a
runnable example (a ``` block in its doc comment).

    for c in nullspace-core nullspace-io nullspace-symbolic; do
      cargo +nightly rustdoc -p $c --lib -- -Z unstable-options --output-format json
    done
    python3 scripts/doc-coverage.py target/doc/nullspace_core.json [--all]   # and _io, _symbolic

The library is three crates behind the `nullspace` facade (which only re-exports): run the
script on each crate's JSON.

Struct fields and enum variants need docs only. A method without its own example counts as
covered when the example of its type (or of its impl block) calls it (`.name(` or
`::name(`); those are listed with `c`. Exit status 1 when an item has no docs or an item
that needs an example has none and is not covered.
"""
import json
import sys

d = json.load(open(sys.argv[1]))
idx = d["index"]
rows = []  # (kind, path, has_docs, example: True/False/None, covered, location)
seen = set()


def get(i):
    return idx.get(str(i))


def kind_of(it):
    return next(iter(it["inner"]))


def visit(i, path, context_docs=""):
    it = get(i)
    if it is None or it["crate_id"] != 0 or it["id"] in seen:
        return
    k = kind_of(it)
    inner = it["inner"][k]
    if k == "use":
        target = inner.get("id")
        if target is not None:
            visit(target, path)
        return
    seen.add(it["id"])
    name = it.get("name") or ""
    p = path + ("::" + name if name else "")
    docs = it.get("docs") or ""
    span = it.get("span") or {}
    loc = f"{span.get('filename', '?')}:{(span.get('begin') or [0])[0]}"
    if k in ("struct_field", "variant"):
        rows.append((k, p, bool(docs.strip()), None, False, loc))
    elif k != "impl":
        has = "```" in docs
        covered = (not has) and k == "function" and (
            f".{name}(" in context_docs or f"::{name}(" in context_docs
        )
        rows.append((k, p, bool(docs.strip()), has, covered, loc))
    if k == "module":
        for c in inner["items"]:
            visit(c, p)
    elif k in ("struct", "enum"):
        if k == "struct":
            kd = inner["kind"]
            fields = kd.get("plain", {}).get("fields", []) if "plain" in kd else (kd.get("tuple") or [])
            for f in fields:
                if f is not None:
                    visit(f, p)
        else:
            for v in inner["variants"]:
                visit(v, p)
        for im in inner["impls"]:
            visit(im, p, docs)
    elif k == "variant":
        vk = inner["kind"]
        if isinstance(vk, dict) and "struct" in vk:
            for f in vk["struct"]["fields"]:
                visit(f, p)
    elif k == "trait":
        for c in inner["items"]:
            visit(c, p, docs)
    elif k == "impl":
        if inner.get("trait") is None and not inner.get("is_synthetic") and inner.get("blanket_impl") is None:
            for c in inner["items"]:
                visit(c, path, context_docs + (it.get("docs") or ""))


visit(d["root"], "")
need = [r for r in rows if r[3] is not None]
print(f"public items: {len(rows)} ({len(need)} that need an example, {len(rows) - len(need)} fields and variants)")
print(f"without docs: {sum(1 for r in rows if not r[2])}")
print(f"with their own example: {sum(1 for r in need if r[3])} / {len(need)}")
print(f"covered by their type's example: {sum(1 for r in need if r[4])}")
missing = [r for r in need if not r[3] and not r[4]]
print(f"missing: {len(missing)}")
show_all = "--all" in sys.argv
for r in rows:
    flag = ("D" if r[2] else "-") + ("E" if r[3] else "." if r[3] is None else "c" if r[4] else "-")
    if show_all or not r[2] or (r[3] is False and not r[4]):
        print(f"{flag} {r[0]:12} {r[1]:70} {r[5]}")
sys.exit(1 if missing or any(not r[2] for r in rows) else 0)
