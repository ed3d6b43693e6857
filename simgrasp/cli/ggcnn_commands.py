"""``simgrasp ggcnn``: train a GG-CNN, and evaluate one with the rectangle metric.

::

    simgrasp ggcnn train --data DIR --out PATH --epochs N [--resume PATH] [--images SPEC]
    simgrasp ggcnn eval --data DIR --checkpoint PATH [--split image|object] --json OUT

``--images`` selects images as ``simgrasp train/eval --images`` does (a JSON list of image
ids, or ``FILE:KEY``). ``eval --split`` is short for the held-out images of a simulated
dataset, ``--images GENERATION:splits.<split>_test_images``, where ``GENERATION`` is the
``generation.json`` in ``DIR`` or its parent (``simgrasp dataset`` writes it beside
``DIR = .../images``). A :class:`~simgrasp.errors.UserError` (a bad argument, a missing
file, an unusable checkpoint) is one line on stderr and exit code 2, as everywhere in
``simgrasp``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import torch

from simgrasp.cli.arguments import positive_int
from simgrasp.cli.commands import command_help
from simgrasp.cli.detector_commands import add_simulate_options, selected_indices, simulated_top1
from simgrasp.data.cornell import CornellDataset
from simgrasp.data.splits import SPLITS
from simgrasp.detectors.common.evaluation import evaluate, format_tables, paper_tables
from simgrasp.detectors.common.training_data import UNLABELLED_MODES
from simgrasp.detectors.ggcnn.checkpoint import ggcnn_from_checkpoint, load_ggcnn_file
from simgrasp.detectors.ggcnn.inference import GGCNNDetector
from simgrasp.detectors.ggcnn.model import GGCNN_INPUT_MODES, GGCNNConfig
from simgrasp.detectors.ggcnn.training import GGCNNTrainConfig, train_ggcnn
from simgrasp.errors import UserError
from simgrasp.output_paths import writable_file, write_text_atomically

#: The file of a simulated dataset that holds its held-out splits.
GENERATION_FILE = "generation.json"
_IMAGES_HELP = (
    "only these images: a JSON file holding a list of image ids, or FILE:KEY for a list "
    "inside it (dots descend, e.g. DIR/../generation.json:splits.train_images)"
)


def split_images_spec(data: Path, split: str) -> str:
    """The ``--images`` spec of ``split``'s held-out images of the dataset at ``data``."""
    found = [p / GENERATION_FILE for p in (data, data.parent) if (p / GENERATION_FILE).is_file()]
    if not found:
        raise UserError(
            f"--split {split} needs the dataset's {GENERATION_FILE} in {data} or its parent "
            "(simgrasp dataset writes it); give --images FILE[:KEY] instead"
        )
    return f"{found[0]}:splits.{split}_test_images"


def _print_progress(row: dict) -> None:
    print(
        f"epoch {row['epoch']:4d}  step {row['step']:6d}  loss {row['loss']:.5f}  "
        f"Q {row['quality']:.5f}  cos {row['cos']:.5f}  sin {row['sin']:.5f}  "
        f"W {row['width']:.5f}  {row['epoch_s']:.0f} s",
        flush=True,
    )


def _train(args: argparse.Namespace) -> int:
    writable_file(args.out, "--out")
    log = writable_file(args.log or args.out.with_suffix(".log.jsonl"), "--log")
    torch.set_num_threads(args.threads)
    config = GGCNNConfig(input_mode=args.input)
    train_config = GGCNNTrainConfig(
        epochs=args.epochs,
        batch_size=args.batch_size,
        learning_rate=args.lr,
        augment=not args.no_augment,
        seed=args.seed,
        unlabelled=args.unlabelled,
    )
    dataset = CornellDataset(args.data)
    indices = selected_indices(dataset, args.images)
    print(
        f"training GG-CNN ({config.input_mode}) on {len(indices)} images of {args.data}; log {log}"
    )
    checkpoint = train_ggcnn(
        dataset, indices, config, train_config, args.out, log, args.resume, progress=_print_progress
    )
    print(f"wrote {args.out} after {checkpoint.metadata['epoch']} epochs")
    return 0


def _eval(args: argparse.Namespace) -> int:
    for option in ("json", "rows"):
        if getattr(args, option) is not None:
            writable_file(getattr(args, option), f"--{option}")
    if args.split is not None and args.images is not None:
        raise UserError("give --split or --images, not both")
    torch.set_num_threads(args.threads)
    dataset = CornellDataset(args.data)
    spec = split_images_spec(args.data, args.split) if args.split is not None else args.images
    indices = selected_indices(dataset, spec)
    checkpoint = load_ggcnn_file(args.checkpoint)
    detector = GGCNNDetector(ggcnn_from_checkpoint(checkpoint, args.checkpoint))
    trained = set(checkpoint.metadata.get("train_image_ids", []))
    seen = sum(dataset.image_ids[i] in trained for i in indices)
    rows = evaluate(detector, dataset, indices)
    tables = paper_tables(rows)
    print(f"{len(rows)} images of {args.data} ({spec or 'all'}), checkpoint {args.checkpoint}")
    if seen:
        print(f"warning: {seen} of these images were trained on", file=sys.stderr)
    print(format_tables({args.split or "all": tables}))
    records = [r.to_dict() for r in rows]
    payload = {
        "tables": tables,
        "images": len(rows),
        "images_trained_on": seen,
        "split": args.split,
        "images_spec": spec,
        "checkpoint": str(args.checkpoint),
    }
    if args.simulate is not None:
        payload["simulated"] = simulated_top1(args.simulate, rows, records, args.workers)
    if args.rows is not None:
        write_text_atomically(args.rows, "".join(json.dumps(r) + "\n" for r in records))
    if args.json is not None:
        write_text_atomically(args.json, json.dumps(payload, indent=2))
        print(f"wrote {args.json}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "ggcnn", help=command_help("ggcnn"), description="GG-CNN (Morrison et al. 2018)."
    )
    commands = parser.add_subparsers(dest="ggcnn_command", required=True, parser_class=type(parser))
    defaults = GGCNNTrainConfig()

    p = commands.add_parser("train", help="train a GG-CNN on a Cornell-layout dataset")
    p.add_argument("--data", type=Path, required=True, help="Cornell-layout dataset folder")
    p.add_argument("--out", type=Path, required=True, help="checkpoint file to write")
    p.add_argument("--epochs", type=positive_int, default=defaults.epochs)
    p.add_argument("--resume", type=Path, help="checkpoint to continue from")
    p.add_argument("--images", help=_IMAGES_HELP)
    p.add_argument("--log", type=Path, help="JSON-lines log (default: OUT with .log.jsonl)")
    p.add_argument("--input", choices=GGCNN_INPUT_MODES, default=GGCNNConfig().input_mode)
    p.add_argument("--batch-size", type=positive_int, default=defaults.batch_size)
    p.add_argument("--lr", type=float, default=defaults.learning_rate, help="Adam learning rate")
    p.add_argument("--no-augment", action="store_true", help="centre crop only")
    p.add_argument(
        "--unlabelled",
        choices=UNLABELLED_MODES,
        default=defaults.unlabelled,
        help="an object pixel in no label's centre third: Q = 0 (GG-CNN's, default) or "
        "ignored, no loss there (for sparsely labelled clutter)",
    )
    p.add_argument("--seed", type=int, default=defaults.seed)
    p.add_argument("--threads", type=positive_int, default=1, help="torch CPU threads")
    p.set_defaults(func=_train)

    p = commands.add_parser("eval", help="top-1 accuracy tables (the paper's III, IV)")
    p.add_argument("--data", type=Path, required=True, help="Cornell-layout dataset folder")
    p.add_argument("--checkpoint", type=Path, required=True)
    p.add_argument("--split", choices=SPLITS, help="the dataset's held-out images of this split")
    p.add_argument("--images", help=_IMAGES_HELP)
    p.add_argument("--json", type=Path, help="write the tables here")
    p.add_argument("--rows", type=Path, help="write one JSON line per image here")
    add_simulate_options(p)
    p.add_argument("--threads", type=positive_int, default=1, help="torch CPU threads")
    p.set_defaults(func=_eval)
