"""The first preparation's time per mesh, read from a preparation cache's entries:
``python scripts/user_meshes/first_run_times.py CACHE_DIR``."""

from __future__ import annotations

import json
import sys
from pathlib import Path


def main() -> None:
    entries = [json.loads(p.read_text()) for p in sorted(Path(sys.argv[1]).glob("*/meta.json"))]
    seconds = sorted(e["preparation_s"] for e in entries)
    print(
        f"{len(entries)} meshes prepared; preparation time summed over meshes "
        f"{sum(seconds):.0f} s, median {seconds[len(seconds) // 2]:.0f} s, longest "
        f"{seconds[-1]:.0f} s"
    )


if __name__ == "__main__":
    main()
