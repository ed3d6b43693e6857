"""Prepare a folder of user meshes as ``simgrasp run --objects-dir`` does, and write each
mesh's outcome as JSON lines (the refusal table's data).

    python scripts/user_meshes/prepare_folder.py MESH_DIR CACHE_DIR OUT.jsonl

Works with this checkout's simgrasp and with an older one on ``PYTHONPATH`` (the "before"
table: HEAD 580ca24, whose assets have no ``collision`` record).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from simgrasp.objects.user_meshes import find_mesh_files, load_objects_dir


def main() -> None:
    folder, cache, out = Path(sys.argv[1]), Path(sys.argv[2]), Path(sys.argv[3])
    started = time.perf_counter()
    assets, warnings = load_objects_dir(
        folder, cache_dir=cache, progress=lambda line: print(line, file=sys.stderr, flush=True)
    )
    seconds = time.perf_counter() - started
    by_name = {a.name: a for a in assets}
    with out.open("w") as f:
        for file, _ in find_mesh_files(folder):
            asset = by_name.get(file.stem)
            notes = [w.split(": ", 1)[1] for w in warnings if w.startswith(f"{file}: ")]
            collision = getattr(asset, "collision", None) if asset else None
            row = {
                "mesh": file.name,
                "accepted": asset is not None,
                "collision": collision.as_dict() if collision else None,
                "parts": len(asset.collision_meshes) if asset else None,
                "notes": notes,
            }
            f.write(json.dumps(row) + "\n")
        f.write(json.dumps({"preparation_s": round(seconds, 1), "accepted": len(assets)}) + "\n")
    print(f"{len(assets)} accepted in {seconds:.1f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
