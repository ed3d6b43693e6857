"""Does the labeller's free gripper judge a grasp as the arm does?

Every executed grasp of the committed ``paper`` runs of ``oracle``, ``default`` and ``pca``
(``results/paper/<policy>/trials.jsonl``: the object's rest pose, the grasp in the robot
frame, which is the world frame up to the calibration error, and the trial's drawn friction)
is tried again by the free gripper that labels the simulated dataset
(:class:`~simgrasp.control.free_gripper.FreeGripperWorld`), once as it is now and once as it
was until 104f96f (lift 10 cm at 0.4 m/s, hold 0.5 s, success at 8 cm), and its outcome is
set beside the arm's. A trial the arm failed for a reason no free gripper has (``unreachable``:
the arm's reach; collisions of the arm's links) counts as a disagreement where the free
gripper holds. Prints a Markdown table and writes it with ``--out``. Usage, from the
repository root (about 3 min on one core):

    python results/labels/free_gripper_agreement.py --out results/labels/free_gripper_agreement.md
"""

from __future__ import annotations

import argparse
import json
from collections import Counter, defaultdict
from dataclasses import replace
from pathlib import Path

import numpy as np

import simgrasp  # noqa: F401  (sets MUJOCO_GL before MuJoCo loads)
from simgrasp.control.execution import ExecutionConfig
from simgrasp.control.free_gripper import FreeGraspConfig, FreeGripperWorld
from simgrasp.grasp.pose import GraspPose
from simgrasp.sim.objects.library import load_library
from simgrasp.sim.world import WorldConfig, set_object_friction

RUNS = {p: Path("results/paper") / p / "trials.jsonl" for p in ("oracle", "default", "pca")}
#: The free gripper until 104f96f: its own shorter lift, faster, a shorter hold, a lower bar.
BEFORE = FreeGraspConfig(
    execution=replace(
        ExecutionConfig(), lift_m=0.10, lift_speed_m_s=0.4, hold_s=0.5, success_lift_m=0.08
    )
)
GRIPPERS = {"now": FreeGraspConfig(), "before 104f96f": BEFORE}


def executed_grasps() -> list[dict]:
    """The rows of :data:`RUNS` whose trial executed a grasp, each with its policy."""
    rows = []
    for policy, path in RUNS.items():
        for line in path.read_text().splitlines():
            row = json.loads(line)
            if row.get("grasp_pose_robot") is not None:
                rows.append({**row, "policy": policy})
    return rows


def free_outcome(world: FreeGripperWorld, row: dict) -> tuple[bool, str | None]:
    """Whether the free gripper holds the object with the row's grasp, pose and friction, and
    its failure (None when it held)."""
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
    )
    return bool(result.success), None if result.failure is None else result.failure.value


def main(out: Path | None) -> None:
    library, rows = load_library(), executed_grasps()
    # gripper -> object -> Counter of (arm held, free gripper held)
    tallies: dict[str, dict[str, Counter]] = {g: defaultdict(Counter) for g in GRIPPERS}
    # gripper -> Counter of (arm's failure, free gripper's failure) where they disagree
    reasons: dict[str, Counter] = {g: Counter() for g in GRIPPERS}
    for name, config in GRIPPERS.items():
        worlds: dict[str, FreeGripperWorld] = {}
        for row in rows:
            obj = row["object"]
            if obj not in worlds:
                worlds[obj] = FreeGripperWorld(library.get(obj), WorldConfig(), config)
            held, failure = free_outcome(worlds[obj], row)
            key = (bool(row["success"]), held)
            tallies[name][obj][key] += 1
            if key[0] != key[1]:
                reasons[name][(row["failure"] or "held", failure or "held")] += 1
    lines = [
        f"Executed grasps of {', '.join(f'`{p}`' for p in RUNS)} under `paper` "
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
    parser.add_argument("--out", type=Path, default=None)
    main(parser.parse_args().out)
