"""Label coverage of committed rows under other label settings, without re-running trials.

For each successful trial of a committed run: the object is put back in the pose the row
recorded, the head camera renders the view, the view's ground truth is computed with the
given :class:`~simgrasp.groundtruth.grasp_labels.LabelConfig` changes, and the row's executed
rectangle is judged against it with the paper's metric (Jaccard > 0.25, angle < 30°). With
no changes it reproduces each row's ``detection_ok`` and ``n_ground_truth`` (checked; a
mismatch is printed). Usage, from the repository root:

    python scripts/results/labels/relabel_coverage.py results/hole_lifting/paper/pca \
        [max_width_m=0.1 ...]
    python scripts/results/labels/relabel_coverage.py results/hole_lifting/heldout/pca \
        library=/tmp/heldout

(``library=DIR``: the run's objects come from that library folder, e.g. the held-out meshes
made by ``python -m simgrasp.objects.generators.heldout --out DIR --seed 0 --per-kind 8``.)
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from dataclasses import replace
from pathlib import Path

import simgrasp  # noqa: F401  (sets MUJOCO_GL before MuJoCo loads)
from simgrasp.bench.trial import ObjectSession, TrialConfig, view_ground_truth
from simgrasp.grasp.rectangle import rectangle_metric
from simgrasp.objects.library import load_library


def main(run_dir: Path, changes: dict[str, float | int], library_dir: Path | None) -> None:
    base = TrialConfig()
    config = replace(base, labels=replace(base.labels, **changes))
    rows = [json.loads(line) for line in (run_dir / "trials.jsonl").read_text().splitlines()]
    library = load_library() if library_dir is None else load_library(library_dir)
    per_object: dict[str, list[int]] = defaultdict(lambda: [0, 0])
    mismatches = 0
    for name in dict.fromkeys(r["object"] for r in rows):
        session = ObjectSession(library.get(name), config)
        for row in (r for r in rows if r["object"] == name and r["success"]):
            session.world.reset()
            pose = row["object_pose"]
            session.world.set_object_pose(pose["position_m"], pose["quat_wxyz"])
            frame = session.camera.capture(session.world.data)
            gt, _ = view_ground_truth(session, frame, [0], config.labels)
            g = row["grasp"]
            rect = [g["x"], g["y"], g["w"], g["h"], g["theta_deg"]]
            ok = bool(rectangle_metric(rect, gt)) if len(gt) else False
            if not changes and (ok != bool(row["detection_ok"]) or len(gt) != row["n_ground_truth"]):
                mismatches += 1
            per_object[name][0] += 1
            per_object[name][1] += ok
        session.close()
    successes = sum(v[0] for v in per_object.values())
    matched = sum(v[1] for v in per_object.values())
    below = ", ".join(f"{n} {v[1]}/{v[0]}" for n, v in per_object.items() if v[1] < 0.95 * v[0])
    print(f"{run_dir} {changes or 'as committed'}: {matched} / {successes} successful trials "
          f"match a label ({100 * matched / max(successes, 1):.1f} %); below 95 %: {below}")
    if not changes:
        print(f"rows not reproduced: {mismatches}")


if __name__ == "__main__":
    pairs = dict(arg.split("=", 1) for arg in sys.argv[2:])
    library_arg = pairs.pop("library", None)
    main(
        Path(sys.argv[1]),
        {key: int(value) if value.isdigit() else float(value) for key, value in pairs.items()},
        None if library_arg is None else Path(library_arg),
    )
