"""How many ground-truth labels hold the object when tried by physics, per object and per
label source (antipodal pairs, plate closing model).

For each object of the library (natural pose): it is spawned at ``--views`` random poses in
the workspace and settled; the head camera renders each view; the view's ground truth is
computed twice, from the antipodal candidates alone and from the plate model's alone
(:class:`~simgrasp.groundtruth.grasp_labels.LabelConfig` with the other source switched off); up to
``--per-view`` labels of each are tried by the free gripper from straight above, exactly as
the dataset's labels are verified (:func:`~simgrasp.datagen.label_verification.
verify_grasps`). The candidates are those a trial uses (same seed, same friction rule). Prints a Markdown table and writes it with ``--out``. Usage, from the
repository root:

    python scripts/results/labels/label_precision.py --views 2 --per-view 10 --out results/labels/label_precision.md
"""

from __future__ import annotations

import argparse
import zlib
from dataclasses import replace
from pathlib import Path

import numpy as np

import simgrasp  # noqa: F401  (sets MUJOCO_GL before MuJoCo loads)
from simgrasp.bench.trial import TrialConfig, object_labels
from simgrasp.control.arm_scene import ArmScene
from simgrasp.control.free_gripper import FreeGripperWorld
from simgrasp.datagen.label_verification import VerificationConfig, verify_grasps
from simgrasp.groundtruth.candidate_cache import cached_object_grasp_candidates, default_cache_dir
from simgrasp.groundtruth.grasp_labels import ground_truth_grasps
from simgrasp.objects.library import load_library

SOURCES = {"antipodal": {"n_plate_lines": 0}, "plate": {"n_samples": 0}}


def main(views: int, per_view: int, out: Path | None, seed: int) -> None:
    base = TrialConfig()
    library = load_library()
    verification = VerificationConfig(max_candidates=per_view)
    lines = [
        f"Labels tried by the free gripper: {views} views per object, up to {per_view} labels "
        f"of each source per view (seed {seed}).",
        "",
        "| object | antipodal held / tried | plate held / tried |",
        "|---|---|---|",
    ]
    totals = {name: [0, 0] for name in SOURCES}
    for name in library.names():
        asset = library.get(name)
        scene = ArmScene(asset, base.world)
        gripper = FreeGripperWorld(asset, base.world, verification.grasp)
        rng = np.random.default_rng([seed, len(name)])
        sources = {}
        for source, change in SOURCES.items():
            labels = object_labels(asset, replace(base.labels, **change))
            sources[source] = labels, cached_object_grasp_candidates(
                asset.visual_mesh, zlib.crc32(name.encode()), labels, default_cache_dir()
            )
        counts = {source: [0, 0] for source in SOURCES}
        world = scene.world
        for _ in range(views):
            world.reset()
            position, quat = world.spawn_object(rng)
            frame = scene.camera.capture(world.data)
            for source, (labels, candidates) in sources.items():
                grasps = ground_truth_grasps(
                    candidates, world.T_world_object(), world.table_height_m, frame, labels
                )
                verified = verify_grasps(gripper, [(position, quat)], grasps, rng, verification)
                counts[source][0] += len(verified.positives)
                counts[source][1] += verified.n_tried
        scene.close()
        cells = []
        for source, (held, tried) in counts.items():
            totals[source][0] += held
            totals[source][1] += tried
            cells.append(f"{held} / {tried}")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
        print(lines[-1], flush=True)
    share = {s: 100.0 * h / max(t, 1) for s, (h, t) in totals.items()}
    lines.append(
        "| **all** | "
        + " | ".join(f"**{h} / {t} ({share[s]:.1f} %)**" for s, (h, t) in totals.items())
        + " |"
    )
    text = "\n".join(lines) + "\n"
    print(lines[-1])
    if out is not None:
        out.write_text(text)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--views", type=int, default=2)
    parser.add_argument("--per-view", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    main(args.views, args.per_view, args.out, args.seed)
