#!/usr/bin/env bash
# Issue 33: every reasonable user mesh enters the benchmark. Regenerates this folder's files on a
# 2-core CPU (about an hour, most of it CoACD and the trials). Run from the repository root.
set -euo pipefail
out=results/user_meshes
meshes=/tmp/blobs
cache=/tmp/simgrasp_cache  # its objects/ is the preparation cache the CLI reads below
rm -rf "$meshes" /tmp/cache_head "$cache"
python scripts/user_meshes/generate_blobs.py "$meshes" --count 32 --seed 0

# The chain's settings, chosen on training shapes (never the benchmark's objects).
# (Stopped after 16 rows, on the third shape, to leave the shared CPU to the runs below.)
rm -f "$out/chain_choice.jsonl"
python scripts/user_meshes/choose_chain.py "$out/chain_choice.jsonl" --shapes 6

# Before: HEAD 580ca24's preparation (no fallback, no repair), from a copy of that commit.
head=/tmp/head580
rm -rf "$head" && mkdir "$head" && git archive 580ca24 simgrasp | tar -x -C "$head"
ln -s "$PWD/assets" "$head/assets"
PYTHONPATH="$head" python scripts/user_meshes/prepare_folder.py "$meshes" \
    /tmp/cache_head "$out/before_head580.jsonl"

# After, first run: this checkout, processes in parallel on parts of the folder (symlinks:
# the cache key is the file's bytes, not its name) into one cache; each mesh's time is in
# its cache entry's meta.json (preparation_s). a, b, c: thirds of the folder in order; d, e
# (started 10 minutes later, the CPU being shared): the last five of b and c in reverse order,
# f (8 minutes after those): the last four of a in reverse order,
# so each mesh is prepared once (a part finds the other's entries in the cache).
part() {  # part NAME LINES [reverse]
    rm -rf "/tmp/blobs_$1" && mkdir "/tmp/blobs_$1"
    local i=0
    for f in $(ls "$meshes" | sort | sed -n "$2p" | sort ${3:+-r}); do
        ln -s "$meshes/$f" "/tmp/blobs_$1/${3:+r${i}_}$f"; i=$((i + 1))
    done
    nice -n 10 python scripts/user_meshes/prepare_folder.py "/tmp/blobs_$1" "$cache/objects" \
        "/tmp/after_$1.jsonl" &
}
part a 1,11; part b 12,22; part c 23,32
sleep 600
part d 18,22 reverse; part e 28,32 reverse
sleep 480
part f 8,11 reverse
wait
# After, second run on the whole folder: every outcome (refusals too) comes from the cache.
python scripts/user_meshes/prepare_folder.py "$meshes" "$cache/objects" "$out/after.jsonl"
python scripts/user_meshes/first_run_times.py "$cache/objects" > "$out/first_run_times.md"
python scripts/user_meshes/refusal_table.py "before (580ca24)=$out/before_head580.jsonl" \
    "after=$out/after.jsonl" > "$out/refusal_table.md"

# The accepted meshes in trials: the CLI finds every preparation in the cache (no CoACD). One
# trial per mesh (the CPU is shared), in two parts: the 20 meshes accepted while the rest were
# still being prepared, then the other 9.
accepted() {  # accepted FOLDER: symlinks to the meshes after.jsonl accepts, part 1 or 2
    rm -rf "$1" && mkdir "$1"
    python - "$1" "$out/after.jsonl" "$2" <<'PY'
import json, sys
from pathlib import Path
folder, rows, part = Path(sys.argv[1]), sys.argv[2], sys.argv[3]
first = {f"blob_{i:02d}" for i in (0, 1, 2, 3, 4, 5, 11, 12, 13, 14, 15, 16, 17, 18, 19, 22, 23, 25, 30, 31)}
for line in open(rows):
    row = json.loads(line)
    if row.get("accepted") and (row["mesh"][:7] in first) == (part == "1"):
        (folder / row["mesh"]).symlink_to(Path("/tmp/blobs") / row["mesh"])
PY
}
for part in 1 2; do
    accepted "/tmp/blobs_ready$part" "$part"
    for policy in oracle pca; do
        SIMGRASP_CACHE_DIR="$cache" nice -n 10 simgrasp run --objects-dir "/tmp/blobs_ready$part" \
            --policy "$policy" --trials 1 --workers 1 --out "$out/${policy}_part$part" --overwrite &
    done
    wait
done
