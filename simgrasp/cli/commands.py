"""The ``simgrasp`` commands: each one's module and one-line help, in ``--help`` order.

``simgrasp --help`` lists the commands from this table alone, importing none of their
modules (which bring MuJoCo, torch and trimesh); ``simgrasp CMD ...`` imports only CMD's
module, whose ``register(subparsers)`` builds its parsers with these help lines.
"""

from __future__ import annotations

SIM = "simgrasp.cli.sim_commands"
DETECTOR = "simgrasp.cli.detector_commands"
DATASET = "simgrasp.cli.dataset_commands"
GGCNN = "simgrasp.cli.ggcnn_commands"

#: command -> (module that registers it, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "run": (SIM, "run closed-loop grasp trials and print the paper's robot table"),
    "compare": (SIM, "run several policies on the identical trial list and test their difference"),
    "regress": (
        SIM,
        "the regression benchmark: a small fixed run checked against a committed baseline",
    ),
    "endurance": (
        SIM,
        "many seeded trials in one process: crashes and memory (a benchmark, not a test)",
    ),
    "objects": (SIM, "list the object library"),
    "calibrate": (SIM, "run the 4-point camera-robot calibration and print its residual and error"),
    "report": (SIM, "recompute summary.json and table.md of a run from its trials.jsonl"),
    "train": (DETECTOR, "train the grasp detector on a Cornell-layout dataset"),
    "eval": (DETECTOR, "top-1 accuracy tables (paper's III, IV) of a checkpoint"),
    "export": (
        DETECTOR,
        "a detector checkpoint for shipping: no optimiser state, optionally float16 weights",
    ),
    "cv": (DETECTOR, "k-fold cross-validation, image- or object-wise"),
    "table2": (
        DETECTOR,
        "the paper's Table II ablation (RGB/RGD, C4/C5, k) at equal budgets on held-out splits",
    ),
    "ggcnn": (GGCNN, "GG-CNN, the second detector family: train and evaluate one"),
    "bench": (DETECTOR, "benchmarks: matching (Table I), detector speed, a trial's cost"),
    "dataset": (
        DATASET,
        "render a simulated grasp dataset with physics-verified labels (Cornell layout)",
    ),
    "relabel": (
        DATASET,
        "denser labels for some of a simulated dataset's images: more candidates verified",
    ),
    "label-detections": (
        DATASET,
        "label a simulated dataset's images where a detector is confident: its top "
        "rectangles executed in each image's scene",
    ),
}


def command_help(name: str) -> str:
    """The one-line help of command ``name``."""
    return COMMANDS[name][1]
