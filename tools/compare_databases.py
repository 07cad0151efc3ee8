#!/usr/bin/env python3
"""Compare the entries of two rov-oc databases, entry by entry, from `rov-oc db show --json`.

Usage: tools/compare_databases.py OLD_BINARY OLD.rovdb NEW_BINARY NEW.rovdb

Each database is read by the binary that wrote it (a database of another format version is
refused by the other build). For every flat index of the grid it prints nothing when the
entries are equal and the fields that differ otherwise, with their values; at the end, the
number of entries compared, of fields compared, of fields that differ and the largest relative
difference, and which fields differ. Exit code 0 if every entry is equal, 1 otherwise. The
file name is not compared, nor the `problem` and `built_with` blocks (the header's
description: vehicle parameters in their file form, the objective text) unless `--all`.
"""

import json
import re
import subprocess
import sys


def show(binary, db, index):
    out = subprocess.run(
        [binary, "db", "show", db, "--case", str(index), "--json"],
        capture_output=True, text=True, check=True,
    ).stdout
    return json.loads(out)


def walk(a, b, path, diffs, stats):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                diffs.append((path + "." + k, a.get(k, "<missing>"), b.get(k, "<missing>")))
            else:
                walk(a[k], b[k], path + "." + k, diffs, stats)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            diffs.append((path, f"{len(a)} items", f"{len(b)} items"))
            return
        for i, (x, y) in enumerate(zip(a, b)):
            walk(x, y, f"{path}[{i}]", diffs, stats)
    else:
        stats["fields"] += 1
        if a != b:
            diffs.append((path, a, b))
            if isinstance(a, (int, float)) and isinstance(b, (int, float)):
                rel = abs(a - b) / max(abs(a), abs(b), 1e-300)
                stats["max_rel"] = max(stats["max_rel"], rel)


def main():
    args = [a for a in sys.argv[1:] if a != "--all"]
    everything = "--all" in sys.argv
    if len(args) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    old_bin, old_db, new_bin, new_db = args
    stats = {"fields": 0, "max_rel": 0.0, "by_field": {}}
    differing, entries, index = 0, 0, 0
    while True:
        try:
            a = show(old_bin, old_db, index)
        except subprocess.CalledProcessError:
            break
        b = show(new_bin, new_db, index)
        for doc in (a, b):
            doc.pop("file", None)
            if not everything:
                doc.pop("problem", None)
                doc.pop("built_with", None)
        diffs = []
        walk(a, b, "", diffs, stats)
        entries += 1
        for p, _, _ in diffs:
            name = re.sub(r"\[\d+\]", "[]", p)
            stats["by_field"][name] = stats["by_field"].get(name, 0) + 1
        if diffs:
            differing += len(diffs)
            print(f"entry {index}:")
            for p, x, y in diffs[:20]:
                print(f"  {p}: {x!r} -> {y!r}")
        index += 1
    print(f"{entries} entries, {stats['fields']} fields compared, {differing} differ, "
          f"largest relative difference {stats['max_rel']:.3e}")
    for name, n in sorted(stats["by_field"].items()):
        print(f"  {n:6} x {name}")
    return 0 if differing == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
