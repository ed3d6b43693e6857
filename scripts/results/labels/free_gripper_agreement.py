"""Does the labeller's free gripper judge a grasp as the arm does?

Every executed grasp of the committed ``paper`` runs of ``oracle``, ``default`` and ``pca``
(``results/paper/<policy>/trials.jsonl``: the object's rest pose, the grasp in the robot
frame, which is the world frame up to the calibration error, and the trial's drawn friction)
is tried again by the free gripper that labels the simulated dataset
(:class:`~simgrasp.control.free_gripper.FreeGripperWorld`), once as it is now and once as it
was until 104f96f (lift 10 cm at 0.4 m/s, hold 0.5 s, success at 8 cm), and its outcome is
set beside the arm's. The labeller keeps the fingertips clear of the true table; the arm, of
the table it fitted to the sensed depth (``table_height_m``, a fraction of a millimetre off):
the third row tries the current gripper with the arm's belief, which isolates the grippers'
dynamics from that difference. A trial the arm failed for a reason no free gripper has
(``unreachable``: the arm's reach; collisions of the arm's links) counts as a disagreement
where the free gripper holds. Prints a Markdown table and writes it with ``--out``. Usage, from the
repository root (a few minutes on one core):

    python scripts/results/labels/free_gripper_agreement.py --out results/labels/free_gripper_agreement.md

The same on the held-out meshes nobody tuned the labeller on (``results/heldout/<policy>``;
the meshes regenerated first, their sha256 checked against each run's ``run.json``):

    python -m simgrasp.objects.generators.heldout --out /tmp/heldout --seed 0 --per-kind 8
    python scripts/results/labels/free_gripper_agreement.py --runs results/heldout \
        --objects-dir /tmp/heldout --out results/labels/free_gripper_agreement_heldout.md

results/paper and results/heldout left the tree after 673a4d1: ``git show
673a4d1:results/paper/oracle/trials.jsonl`` (``git archive 673a4d1 results/paper | tar -x -C DIR``
and ``--runs DIR/results/paper`` to run it).
"""

from __future__ import annotations

import argparse
import json
from collections import Counter, defaultdict
from dataclasses import replace
from pathlib import Path

import numpy as np

import simgrasp  # noqa: F401  (sets MUJOCO_GL before MuJoCo loads)
from simgrasp.bench.run_folder import file_sha256
from simgrasp.control.execution import ExecutionConfig
from simgrasp.control.free_gripper import FreeGraspConfig, FreeGripperWorld
from simgrasp.grasp.pose import GraspPose
from simgrasp.objects.asset import ObjectAsset
from simgrasp.objects.library import load_library
from simgrasp.objects.user_meshes import load_objects_dir
from simgrasp.sim.world import WorldConfig, set_object_friction

POLICIES = ("oracle", "default", "pca")
#: The free gripper until 104f96f: its own shorter lift, faster, a shorter hold, a lower bar.
BEFORE = FreeGraspConfig(
    execution=replace(
        ExecutionConfig(), lift_m=0.10, lift_speed_m_s=0.4, hold_s=0.5, success_lift_m=0.08
    )
)
#: name -> (free gripper, whether it keeps clear of the table the trial believed in)
GRIPPERS = {
    "now": (FreeGraspConfig(), False),
    "before 104f96f": (BEFORE, False),
    "now, the trial's sensed table": (FreeGraspConfig(), True),
}


def executed_grasps(runs: Path) -> list[dict]:
    """The rows of ``runs/<policy>/trials.jsonl`` (:data:`POLICIES`) whose trial executed a
    grasp, each with its policy."""
    rows = []
    for policy in POLICIES:
        for line in (runs / policy / "trials.jsonl").read_text().splitlines():
            row = json.loads(line)
            if row.get("grasp_pose_robot") is not None:
                rows.append({**row, "policy": policy})
    return rows


def free_outcome(world: FreeGripperWorld, row: dict, sensed_table: bool) -> tuple[bool, str | None]:
    """Whether the free gripper holds the object with the row's grasp, pose and friction (and,
    with ``sensed_table``, the table height the trial believed), and its failure (None when it
    held)."""
    grasp, pose = row["grasp_pose_robot"], row["object_pose"]
    set_object_friction(world.model, row["object_friction"])
    result = world.try_grasp(
        np.asarray(pose["position_m"]),
        np.asarray(pose["quat_wxyz"]),
        GraspPose(
            np.asarray(grasp["position_m"]),
            np.asarray(grasp["approach"]),
            np.asarray(grasp["jaw_axis"]),
            float(grasp["opening_m"]),
        ),
        row["table_height_m"] if sensed_table else None,
    )
    return bool(result.success), None if result.failure is None else result.failure.value


def run_objects(runs: Path, objects_dir: Path | None) -> dict[str, ObjectAsset]:
    """The objects of the runs by name: the library's, or ``objects_dir``'s meshes; each
    mesh's sha256 must be the one every run recorded (else the grasps were made on other
    meshes)."""
    if objects_dir is None:
        assets = load_library().select("all")
    else:
        assets, _ = load_objects_dir(objects_dir)
    by_name = {a.name: a for a in assets}
    for policy in POLICIES:
        recorded = json.loads((runs / policy / "run.json").read_text())["inputs"]["objects"]
        for entry in recorded:
            asset = by_name.get(entry["name"])
            if asset is None or file_sha256(asset.visual_mesh) != entry["visual_sha256"]:
                raise SystemExit(f"{entry['name']}: not the mesh {runs / policy} was run on")
    return by_name


def main(runs: Path, objects_dir: Path | None, out: Path | None) -> None:
    objects, rows = run_objects(runs, objects_dir), executed_grasps(runs)
    # gripper -> object -> Counter of (arm held, free gripper held)
    tallies: dict[str, dict[str, Counter]] = {g: defaultdict(Counter) for g in GRIPPERS}
    # gripper -> Counter of (arm's failure, free gripper's failure) where they disagree
    reasons: dict[str, Counter] = {g: Counter() for g in GRIPPERS}
    for name, (config, sensed_table) in GRIPPERS.items():
        worlds: dict[str, FreeGripperWorld] = {}
        for row in rows:
            obj = row["object"]
            if obj not in worlds:
                worlds[obj] = FreeGripperWorld(objects[obj], WorldConfig(), config)
            held, failure = free_outcome(worlds[obj], row, sensed_table)
            key = (bool(row["success"]), held)
            tallies[name][obj][key] += 1
            if key[0] != key[1]:
                reasons[name][(row["failure"] or "held", failure or "held")] += 1
    lines = [
        f"Executed grasps of {', '.join(f'`{p}`' for p in POLICIES)} in `{runs}` "
        f"({len(rows)}), tried again by the free gripper; arm held / free gripper held.",
        "",
        "| free gripper | agree | arm held, free failed | arm failed, free held |",
        "|---|---|---|---|",
    ]
    for name, per_object in tallies.items():
        total = sum(per_object.values(), Counter())
        agree = total[(True, True)] + total[(False, False)]
        lines.append(
            f"| {name} | {agree} / {len(rows)} ({100 * agree / len(rows):.1f} %) "
            f"| {total[(True, False)]} | {total[(False, True)]} |"
        )
    lines += ["", "Objects with a disagreement (arm held, free failed / arm failed, free held):"]
    lines += [""]
    lines += ["| object | " + " | ".join(GRIPPERS) + " |", "|---|" + "---|" * len(GRIPPERS)]
    objects = sorted({o for per_object in tallies.values() for o in per_object})
    for obj in objects:
        cells = [tallies[g][obj] for g in GRIPPERS]
        if any(c[(True, False)] or c[(False, True)] for c in cells):
            text = [f"{c[(True, False)]} / {c[(False, True)]}" for c in cells]
            lines.append(f"| {obj} | " + " | ".join(text) + " |")
    lines += ["", "Disagreements by outcome (arm → free gripper: count):", ""]
    for name, counts in reasons.items():
        text = ", ".join(f"{a} → {b}: {n}" for (a, b), n in sorted(counts.items()))
        lines.append(f"- {name}: {text}")
    table = "\n".join(lines) + "\n"
    print(table)
    if out is not None:
        out.write_text(table)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=Path, default=Path("results/paper"))
    parser.add_argument("--objects-dir", type=Path, default=None)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    main(args.runs, args.objects_dir, args.out)
