"""The paired comparisons the README quotes, recomputed from the committed run folders.

Each set of folders ran the identical trial list (same objects, seeds and protocol), so
their rows pair trial by trial; this prints and writes what ``simgrasp compare`` would have
(per-category Wilson intervals, an exact McNemar test per pair, the smallest detectable
difference) without running anything again.

Usage (from the repository root, seconds):

    python scripts/results/comparisons/compare_committed_runs.py
"""

from __future__ import annotations

import json
from pathlib import Path

from simgrasp.analysis.compare import compare_runs, format_comparison
from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.report import read_trials

OUT = Path("results/comparisons")
POLICIES = ("oracle", "pca", "default")
#: The runs made before the lifting fix (472da94), kept for the comparisons made then.
BEFORE = Path("results/before-lifting-fix")
#: name -> (scope, policy label -> its run folder)
SETS = {
    "paper": ("all objects (paper)", {p: Path("results/paper") / p for p in POLICIES}),
    "ideal": ("all objects (ideal)", {p: Path("results/ideal") / p for p in POLICIES}),
    "heldout": ("held-out meshes (paper)", {p: Path("results/heldout") / p for p in POLICIES}),
    "all21": (
        "all objects x 21 (paper)",
        {p: Path("results/comparisons/all21") / p for p in ("pca", "default")},
    ),
}
#: The same before the lifting fix, and the comparisons of checkpoints made then.
SETS |= {
    f"before_fix_{name}": (scope, {p: BEFORE / name / p for p in POLICIES})
    for name, scope in (
        ("paper", "all objects (paper), before the lifting fix"),
        ("ideal", "all objects (ideal), before the lifting fix"),
        ("heldout", "held-out meshes (paper), before the lifting fix"),
    )
}
#: The checkpoints compared before the lifting fix (every folder of a set is of that revision).
SETS |= {
    "finetune": (
        "all objects (paper)",
        {
            "previous default": Path("results/previous-default/paper"),
            "ft_sim_v3b": Path("results/finetune-sim_v3b"),
            "pca": BEFORE / "paper/pca",
        },
    ),
    "finetune_v4": (
        "all objects (paper)",
        {
            "previous default": Path("results/previous-default/paper"),
            "default (ft_sim_v4)": Path("results/finetune-sim_v4"),
            "pca": BEFORE / "paper/pca",
        },
    ),
    "heldout_v4": (
        "held-out meshes (paper)",
        {
            "previous default": Path("results/previous-default/heldout"),
            "default (ft_sim_v4)": BEFORE / "heldout/default",
            "pca": BEFORE / "heldout/pca",
        },
    ),
    "finetune_v4_21": (
        "all objects x 21 (paper)",
        {
            "previous default": Path("results/comparisons/default-pca-all-21/default"),
            "default (ft_sim_v4)": Path("results/comparisons/ft_v4-all-21"),
            "pca": Path("results/comparisons/default-pca-all-21/pca"),
        },
    ),
}
#: The retraining on 10,179 images (not shipped) against the shipped default and pca.
RETRAIN = Path("results/retrain-sim_v4_13500")
SETS |= {
    f"retrain_{name}": (
        scope,
        {
            "default (ft_sim_v4)": default,
            "retrain (sim_v4_13500)": RETRAIN / name,
            "pca": pca,
        },
    )
    for name, scope, default, pca in (
        ("paper", "all objects (paper)", BEFORE / "paper/default", BEFORE / "paper/pca"),
        (
            "all21",
            "all objects x 21 (paper)",
            Path("results/comparisons/ft_v4-all-21"),
            Path("results/comparisons/default-pca-all-21/pca"),
        ),
        (
            "heldout",
            "held-out meshes (paper)",
            BEFORE / "heldout/default",
            BEFORE / "heldout/pca",
        ),
        ("ideal", "all objects (ideal)", BEFORE / "ideal/default", BEFORE / "ideal/pca"),
    )
}

#: The shipped, previous and retrained checkpoints and pca after the lifting fix.
SETS["checkpoints_paper"] = (
    "all objects (paper)",
    {
        "default (ft_sim_v4)": Path("results/paper/default"),
        "previous default": Path("results/previous-default/paper-after-fix"),
        "retrain (sim_v4_13500)": RETRAIN / "paper-after-fix",
        "pca": Path("results/paper/pca"),
    },
)

#: The shipped recipe from the previous checkpoint on the training labels verified on 60
#: candidates per image (results/dense_labels/ft_dense60/), against the shipped one and pca.
SETS["dense_labels_paper"] = (
    "all objects (paper)",
    {
        "default (ft_sim_v4)": Path("results/paper/default"),
        "ft_dense60": Path("results/dense_labels/ft_dense60/paper"),
        "pca": Path("results/paper/pca"),
    },
)

#: The shipped recipe on the training labels re-verified by executing each rectangle as a
#: trial does (relabel --execution lifted; results/lifted_labels/), against the shipped one.
SETS["lifted_labels_paper"] = (
    "all objects (paper)",
    {
        "default (ft_sim_v4)": Path("results/paper/default"),
        "lifted20": Path("results/lifted_labels/paper"),
        "pca": Path("results/paper/pca"),
    },
)

#: The committed sets a candidate checkpoint is compared on: name, scope, and the folder
#: holding that set's rows of the shipped detector (default/) and of pca (pca/).
COMMITTED_SETS = (
    ("paper", "all objects (paper)", Path("results/paper")),
    ("all21", "all objects x 21 (paper)", Path("results/comparisons/all21")),
    ("heldout", "held-out meshes (paper)", Path("results/heldout")),
    ("ideal", "all objects (ideal)", Path("results/ideal")),
)


def against_shipped(
    prefix: str,
    label: str,
    runs: Path,
    run_suffix: str = "",
    paper_extra: dict[str, Path] | None = None,
) -> dict:
    """A candidate's sets ``{prefix}_{set}``: its rows ``runs / (set + run_suffix)`` against
    the shipped detector's and pca's on each of :data:`COMMITTED_SETS`; the `paper` set also
    holds the runs of ``paper_extra`` (label -> folder), after pca."""
    return {
        f"{prefix}_{name}": (
            scope,
            {
                "default (ft_sim_v4)": folder / "default",
                label: runs / f"{name}{run_suffix}",
                "pca": folder / "pca",
                **((paper_extra or {}) if name == "paper" else {}),
            },
        )
        for name, scope, folder in COMMITTED_SETS
    }


#: The shipped recipe on sim_v5, whose labels the free gripper of 104f96f judged as the arm
#: does (results/label_physics/ft_v5/), against the shipped one and pca on each committed set.
SETS |= against_shipped("label_physics", "ft_v5", Path("results/label_physics/ft_v5"))

#: The glass* row's RGB model (results/glass_rgb/ft_rgb/) on all 24 objects, against the
#: shipped RGD one it started from, and pca.
SETS["glass_rgb_paper"] = (
    "all objects (paper)",
    {
        "default (ft_sim_v4, RGD)": Path("results/paper/default"),
        "ft_rgb (RGB)": Path("results/glass_rgb/ft_rgb/paper"),
        "pca": Path("results/paper/pca"),
    },
)

#: The >= 10,000-image retraining on labels judged as the arm judges (sim_v5_13500, leg 1 of
#: results/retrain-sim_v5_13500/train.sh and more.sh), against the shipped checkpoint and pca
#: on each committed set; under `paper` also the same recipe on sim_v4_13500's labels (the
#: same images and steps).
RETRAIN_V5 = Path("results/retrain-sim_v5_13500")
SETS |= against_shipped(
    "retrain_v5",
    "retrain_v5 leg 1",
    RETRAIN_V5,
    "_leg1",
    {"retrain_v4": Path("results/retrain-sim_v4_13500/paper-after-fix")},
)
#: Its later legs, each --resume of the same schedule: leg 2 (20 more minutes, 8,929 steps in
#: all), leg 3 (60 more, 19,105), leg 4 (to the 40th epoch); under `paper` each also beside
#: the leg before it.
for leg in (2, 3, 4):
    SETS |= against_shipped(
        f"retrain_v5_leg{leg}",
        f"retrain_v5 leg {leg}",
        RETRAIN_V5,
        f"_leg{leg}",
        {f"retrain_v5 leg {leg - 1}": RETRAIN_V5 / f"paper_leg{leg - 1}"},
    )

#: Capacity at a size this CPU trains (results/capacity-mobilenet_v3_large/train.sh):
#: MobileNetV3-large C4 from random weights, leg 1 (85 minutes) and leg 2 (105 more, its
#: --resume), against the shipped checkpoint and pca on each committed set; under `paper`
#: leg 1 also beside its control (the shipped architecture by the same recipe for as many
#: steps, control.sh) and leg 4 of the small model's retraining (the full 40-epoch schedule
#: on the same training split), and leg 2 beside leg 1.
CAPACITY = Path("results/capacity-mobilenet_v3_large")
CAPACITY_PAPER_EXTRA = {
    1: {
        "mobilenet_v3_small, leg 1's steps": CAPACITY / "paper_control_small",
        "retrain_v5 leg 4": RETRAIN_V5 / "paper_leg4",
    },
    2: {"mobilenet_v3_large leg 1": CAPACITY / "paper_leg1"},
}
for leg, paper_extra in CAPACITY_PAPER_EXTRA.items():
    SETS |= against_shipped(
        f"capacity_large_leg{leg}",
        f"mobilenet_v3_large leg {leg}",
        CAPACITY,
        f"_leg{leg}",
        paper_extra,
    )

#: What bounds the detector under `paper` (results/paper_bound/run.sh): its best-scored
#: rectangle executed instead of the centre-closest candidate, and exact depth instead of the
#: Kinect-like sensor (calibration and table still sensed), for the shipped checkpoint and
#: leg 2 of the retraining; pca's rows beside them.
BOUND = Path("results/paper_bound")
LEG2_PAPER = RETRAIN_V5 / "paper_leg2"
SETS["paper_bound_selection"] = (
    "all objects (paper)",
    {
        "default, centre-closest": Path("results/paper/default"),
        "default, top-1": BOUND / "top1_default",
        "leg 2, centre-closest": LEG2_PAPER,
        "leg 2, top-1": BOUND / "top1_leg2",
        "pca": Path("results/paper/pca"),
    },
)
SETS["paper_bound_depth"] = (
    "all objects (paper; Kinect-like or exact depth)",
    {
        "default, Kinect": Path("results/paper/default"),
        "default, exact depth": BOUND / "exact_depth_default",
        "leg 2, Kinect": LEG2_PAPER,
        "leg 2, exact depth": BOUND / "exact_depth_leg2",
        "pca, Kinect": Path("results/paper/pca"),
        "pca, exact depth": BOUND / "exact_depth_pca",
    },
)

#: Hole lifting and the pregrasp re-solve (17b27d6, 680723c; results/hole_lifting/run.sh):
#: the README's `paper`, `ideal` and held-out comparisons again, each policy beside its rows
#: from before; the glass* row's RGB model on all 24 objects after it.
HOLE = Path("results/hole_lifting")
for name, scope in (
    ("paper", "all objects (paper)"),
    ("ideal", "all objects (ideal)"),
    ("heldout", "held-out meshes (paper)"),
):
    SETS[f"hole_lifting_{name}"] = (
        f"{scope}, before and after hole lifting",
        {
            f"{policy}{when}": folder / policy
            for policy in POLICIES
            for when, folder in ((" before", Path("results") / name), ("", HOLE / name))
        },
    )
SETS["hole_lifting_glass_rgb"] = (
    "all objects (paper), after hole lifting",
    {
        "default (RGD)": HOLE / "paper/default",
        "ft_rgb (RGB)": HOLE / "glass_star/ft_rgb_all",
        "pca": HOLE / "paper/pca",
    },
)
#: Five times the trials on a new trial list (results/power/run.sh: 24 objects x 50, seed 1).
POWER = Path("results/power")
SETS["power_all50"] = (
    "all objects x 50, seed 1 (paper)",
    {p: POWER / "all50" / p for p in ("pca", "default")},
)


def with_glass_star(folder: Path, star: Path) -> list[TrialRecord]:
    """The rows of ``folder`` with the glass's replaced by those of the glass* run ``star``
    (the same trials): the paper's way of counting its robot table, the RGD model on every
    object but the glass and the RGB model (its `glass*` row) on the glass."""
    rows = [row for row in read_trials(folder) if row.object != "glass"]
    return rows + read_trials(star)


def main() -> None:
    runs = {
        name: (scope, {p: read_trials(f) for p, f in folders.items()})
        for name, (scope, folders) in SETS.items()
    }
    runs["hole_lifting_glass_star"] = (
        "all objects (paper), the glass by the RGB model (the paper's glass*)",
        {
            "default + glass* (RGB)": with_glass_star(
                HOLE / "paper/default", HOLE / "glass_star/paper"
            ),
            "pca": read_trials(HOLE / "paper/pca"),
            "oracle": read_trials(HOLE / "paper/oracle"),
        },
    )
    runs["power_glass_star"] = (
        "all objects x 50, seed 1 (paper), the glass by the RGB model (the paper's glass*)",
        {
            "default + glass* (RGB)": with_glass_star(
                POWER / "all50/default", POWER / "glass_star"
            ),
            "pca": read_trials(POWER / "all50/pca"),
        },
    )
    for name, (scope, trials) in runs.items():
        comparison = compare_runs(trials, scope)
        text = format_comparison(comparison)
        (OUT / f"{name}.md").write_text(text)
        (OUT / f"{name}.json").write_text(json.dumps(comparison, indent=2) + "\n")
        print(f"## {scope}\n\n{text}")


if __name__ == "__main__":
    main()
