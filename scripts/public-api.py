#!/usr/bin/env python3
"""Lists a crate's public items from rustdoc's JSON (one `kind path` a line).

    cargo +nightly rustdoc -p CRATE --lib -- -Z unstable-options --output-format json
    python3 scripts/public-api.py target/doc/CRATE.json

Walks from the crate root through public modules and re-exports (`pub use`
of the crate's own items, and modules of other crates re-exported whole are
listed as one line), and lists modules, types, functions, constants, traits,
each struct's public fields, each enum's variants and every public inherent
method or associated constant. Trait implementations are not listed.
"""
import json
import sys


def main(path):
    doc = json.load(open(path))
    index = doc["index"]
    root = index[str(doc["root"])]
    crate = root["name"]
    out = set()

    def inner(item):
        (kind, body), = item["inner"].items()
        return kind, body

    def visit(item_id, path, seen):
        item = index.get(str(item_id))
        if item is None:
            return
        kind, body = inner(item)
        name = item.get("name")
        if kind == "use":
            target = body.get("id")
            if body.get("is_glob"):
                sub = index.get(str(target)) if target is not None else None
                if sub is not None and "module" in sub["inner"]:
                    for child in sub["inner"]["module"]["items"]:
                        visit(child, path, seen)
                return
            if target is None or str(target) not in index:
                out.add(f"use {'::'.join(path + [body['name']])} = {body['source']}")
                return
            target_item = index[str(target)]
            visit_named(target, target_item, path + [body["name"]], seen)
            return
        visit_named(item_id, item, path + [name], seen)

    def visit_named(item_id, item, path, seen):
        kind, body = inner(item)
        if item.get("visibility") not in ("public", None) and kind != "variant":
            return
        full = "::".join(path)
        if kind == "module":
            out.add(f"mod {full}")
            if item_id in seen:
                return
            for child in body["items"]:
                visit(child, path, seen | {item_id})
            return
        out.add(f"{kind} {full}")
        if kind == "struct":
            fields = body["kind"].get("plain", {}).get("fields", []) if isinstance(body["kind"], dict) else []
            for f in fields:
                field = index.get(str(f))
                if field and field.get("visibility") == "public":
                    out.add(f"field {full}.{field['name']}")
            impls(body.get("impls", []), full)
        elif kind == "enum":
            for v in body.get("variants", []):
                variant = index.get(str(v))
                if variant:
                    out.add(f"variant {full}::{variant['name']}")
            impls(body.get("impls", []), full)
        elif kind in ("union",):
            impls(body.get("impls", []), full)

    def impls(ids, full):
        for i in ids:
            imp = index.get(str(i))
            if imp is None:
                continue
            _, body = inner(imp)
            if body.get("trait") is not None or body.get("blanket_impl") is not None:
                continue
            for m in body.get("items", []):
                member = index.get(str(m))
                if member and member.get("visibility") == "public":
                    k, _ = inner(member)
                    out.add(f"{k} {full}::{member['name']}")

    for child in inner(root)[1]["items"]:
        visit(child, [crate], frozenset())
    for line in sorted(out):
        print(line)


if __name__ == "__main__":
    main(sys.argv[1])
