"""Compare two runs' ``trials.jsonl`` row by row, timings aside (a speed-up must not move a
row). Usage: ``python scripts/results/scale/compare_rows.py RUN_A/trials.jsonl RUN_B/trials.jsonl``;
prints the row counts, how many outcomes differ, how many rows differ in any field, and the
first few differing rows with their fields."""

from __future__ import annotations

import json
import sys


def rows(path: str) -> dict[tuple, dict]:
    out = {}
    for line in open(path):
        row = json.loads(line)
        key = (json.dumps(row.get("scene")), row["object"], row["trial"], row.get("attempt"))
        row.pop("timings", None)
        out[key] = row
    return out


def main(a_path: str, b_path: str) -> None:
    a, b = rows(a_path), rows(b_path)
    common = sorted(set(a) & set(b), key=str)
    outcome = [k for k in common if a[k].get("failure") != b[k].get("failure")]
    differ = [k for k in common if a[k] != b[k]]
    print(
        f"rows {len(a)} vs {len(b)}, common {len(common)}, outcome differs {len(outcome)}, "
        f"any field differs {len(differ)}"
    )
    for key in differ[:5]:
        fields = sorted(f for f in set(a[key]) | set(b[key]) if a[key].get(f) != b[key].get(f))
        print(" ", key[1:], fields)


if __name__ == "__main__":
    main(*sys.argv[1:3])
