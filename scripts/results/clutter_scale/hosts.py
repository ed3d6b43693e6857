"""The same clutter compare made on two machines: how many scenes came out the same.

Clutter scenes are chaotic: a pile settles and topples through many contacts, so a
difference in the last bits of a floating-point result (another CPU, another vectorised
code path in MuJoCo or in a BLAS) can change which object falls where, and from there every
later attempt. This pairs two ``compare.json`` files of the same command (seed, arrangement,
scene list), made on two machines, scene by scene: whether the scene held the same objects at
rest before the first attempt, and per policy whether it took as many attempts and cleared as
many objects.

    python scripts/results/clutter_scale/hosts.py \\
        results/clutter_scale/hosts/pile-s0_first_host.json \\
        results/clutter_scale/pile-s0/compare.json > results/clutter_scale/hosts/pile-s0.md
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("first", type=Path, help="compare.json made on the first machine")
    parser.add_argument("second", type=Path, help="compare.json of the same command elsewhere")
    args = parser.parse_args()
    first, second = (json.loads(p.read_text())["per_scene"] for p in (args.first, args.second))
    scenes = sorted(set(first) & set(second))
    policies = sorted(set.intersection(*(set(first[s]) & set(second[s]) for s in scenes)))
    same_start = [
        s
        for s in scenes
        if all(first[s][p]["on_table"] == second[s][p]["on_table"] for p in policies)
    ]
    print(f"# One clutter compare, two machines: `{args.first}` and `{args.second}`\n")
    print(
        f"{len(scenes)} scenes in both ({len(set(first) ^ set(second))} in one only); "
        f"{len(same_start)} of them held as many objects at rest before the first attempt "
        "on both.\n"
    )
    print("| policy | same objects cleared | same attempts and cleared | cleared, first : second |")
    print("|---|---|---|---|")
    for policy in policies:
        a, b = ([row[s][policy] for s in scenes] for row in (first, second))
        cleared = sum(x["cleared"] == y["cleared"] for x, y in zip(a, b, strict=True))
        both = sum(
            x["cleared"] == y["cleared"] and x["attempts"] == y["attempts"]
            for x, y in zip(a, b, strict=True)
        )
        print(
            f"| {policy} | {cleared} / {len(scenes)} | {both} / {len(scenes)} | "
            f"{sum(x['cleared'] for x in a)} : {sum(y['cleared'] for y in b)} |"
        )


if __name__ == "__main__":
    main()
