"""The refusal table of one or more preparations of a folder (``prepare_folder.py``'s JSON
lines), as Markdown: why meshes were refused, how the accepted ones got their collision
geometry, and what was repaired.

    python scripts/user_meshes/refusal_table.py LABEL=FILE.jsonl [LABEL=FILE.jsonl ...]
"""

from __future__ import annotations

import json
import sys
from collections import Counter
from pathlib import Path

#: A refusal's words -> its row in the table (first match wins).
REASONS = (
    ("decomposition crashed", "convex decomposition crashed"),
    ("decomposition took longer", "convex decomposition timed out"),
    ("failed with every method", "every decomposition method failed"),
    ("not watertight", "not watertight (repair too large or impossible)"),
    ("too big for the gripper", "too big for the gripper (fair)"),
    ("separate bodies", "several bodies in one file"),
    ("triangles, more than", "too many triangles"),
)


def outcome(row: dict) -> str:
    """The table row of one mesh's outcome."""
    if row["accepted"]:
        method = (row.get("collision") or {}).get("method", "CoACD path, no method recorded")
        return f"accepted: {method}"
    refusal = next((n for n in row["notes"] if n.startswith("skipped, ")), "skipped, ?")
    for words, label in REASONS:
        if words in refusal:
            return f"refused: {label}"
    return f"refused: {refusal.removeprefix('skipped, ')}"


def read(path: Path) -> tuple[list[dict], dict]:
    lines = [json.loads(line) for line in path.read_text().splitlines()]
    return lines[:-1], lines[-1]


def main() -> None:
    runs = [arg.split("=", 1) for arg in sys.argv[1:]]
    tables = {label: read(Path(file)) for label, file in runs}
    counts = {label: Counter(outcome(r) for r in rows) for label, (rows, _) in tables.items()}
    keys = sorted({k for c in counts.values() for k in c}, key=lambda k: (k.startswith("r"), k))
    print("| outcome | " + " | ".join(tables) + " |")
    print("|---|" + "---|" * len(tables))
    for key in keys:
        print(f"| {key} | " + " | ".join(str(counts[label][key]) for label in tables) + " |")
    # A mesh that some run found too big does not fit (an older run refused some meshes
    # before it measured them).
    too_big = {
        r["mesh"]
        for rows, _ in tables.values()
        for r in rows
        if "too big for the gripper" in " ".join(r["notes"])
    }
    for label, (rows, total) in tables.items():
        fits = [r for r in rows if r["mesh"] not in too_big]
        accepted = sum(r["accepted"] for r in fits)
        repaired = sum(any(n.startswith("repaired: ") for n in r["notes"]) for r in rows)
        print(
            f"\n{label}: {accepted} of the {len(fits)} meshes that fit the gripper accepted "
            f"({100 * accepted / max(1, len(fits)):.0f}%); {repaired} repaired; "
            f"preparation {total['preparation_s']} s"
        )


if __name__ == "__main__":
    main()
