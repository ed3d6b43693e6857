"""The ``dataset`` command: render a physics-labelled simulated grasp dataset (Cornell layout)."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from simgrasp.cli.arguments import fraction_or_zero, listed_image_ids, positive_int
from simgrasp.cli.commands import command_help
from simgrasp.errors import UserError
from simgrasp.output_paths import writable_folder

#: ``simgrasp.datagen.dense_labels.EXECUTIONS``, named here so that parsing imports no
#: simulator (a test keeps the two equal).
RELABEL_EXECUTIONS = ("top-down", "lifted")


def register(subparsers: argparse._SubParsersAction) -> None:
    from simgrasp.datagen.sim_dataset import DatasetConfig, SplitConfig

    defaults, split_defaults = DatasetConfig(), SplitConfig()
    parser = subparsers.add_parser(
        "dataset",
        help=command_help("dataset"),
        description="Render single-object scenes of procedurally varied training objects "
        "(never the benchmark's instances, never an unseen category) from the head camera; "
        "label the geometric grasp candidates by free-gripper trials; write DIR/images in "
        "the Cornell layout, DIR/objects, DIR/images.jsonl and DIR/generation.json. "
        "Re-running with the same settings skips finished images.",
    )
    parser.add_argument("--out", type=Path, required=True, help="output folder DIR")
    parser.add_argument("--images", type=positive_int, required=True, help="number of images")
    parser.add_argument("--seed", type=int, default=0, help="dataset seed (default 0)")
    parser.add_argument(
        "--workers", type=positive_int, default=1, help="worker processes (default 1)"
    )
    parser.add_argument(
        "--objects",
        type=positive_int,
        default=defaults.n_objects,
        help=f"training object instances (default {defaults.n_objects})",
    )
    parser.add_argument(
        "--candidates",
        type=positive_int,
        default=defaults.verification.max_candidates,
        help="most grasp candidates verified per image "
        f"(default {defaults.verification.max_candidates})",
    )
    parser.add_argument(
        "--clutter",
        type=fraction_or_zero,
        default=defaults.clutter.fraction,
        metavar="FRACTION",
        help="share of the images that are clutter scenes of "
        f"{defaults.clutter.scene.min_objects} to {defaults.clutter.scene.max_objects} "
        "training objects, "
        "in a pile or packed (half each), every candidate verified on its object with the "
        f"others in place (default {defaults.clutter.fraction}: single objects only)",
    )
    parser.add_argument(
        "--split-seed",
        type=int,
        default=split_defaults.seed,
        help=f"seed of the held-out splits in generation.json (default {split_defaults.seed})",
    )
    parser.add_argument(
        "--object-test-fraction",
        type=fraction_or_zero,
        default=split_defaults.object_test_fraction,
        help="share of each family's objects held out for the object-wise test split "
        f"(default {split_defaults.object_test_fraction})",
    )
    parser.add_argument(
        "--image-test-fraction",
        type=fraction_or_zero,
        default=split_defaults.image_test_fraction,
        help="share of the other images held out for the image-wise test split "
        f"(default {split_defaults.image_test_fraction})",
    )
    parser.set_defaults(func=dataset_command)
    _register_relabel(subparsers)
    _register_label_detections(subparsers)


def _add_listed_images(parser: argparse.ArgumentParser, verb: str, example_key: str) -> None:
    """``--data`` (a dataset folder) and ``--images`` (lists of its image ids) for a command
    that works on some images of a dataset: to ``verb`` them, e.g. ``example_key``."""
    parser.add_argument(
        "--data", type=Path, required=True, help="the dataset folder (holding generation.json)"
    )
    parser.add_argument(
        "--images",
        required=True,
        action="append",
        help=f"the images to {verb}: FILE:KEY naming a list of image ids "
        f"(e.g. DIR/generation.json:{example_key}); repeat to add lists",
    )


def _add_out_and_workers(parser: argparse.ArgumentParser) -> None:
    """``--out`` (the output folder) and ``--workers``."""
    parser.add_argument("--out", type=Path, required=True, help="output folder OUT")
    parser.add_argument(
        "--workers", type=positive_int, default=1, help="worker processes (default 1)"
    )


def _register_relabel(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "relabel",
        help=command_help("relabel"),
        description="Re-render the listed images of a dataset made by `simgrasp dataset` and "
        "verify up to --candidates of each view's grasp candidates (the stored ones first, "
        "re-checked) with the same free gripper; write OUT/images (Cornell layout, listed "
        "images only) and OUT/relabel.json. Evaluate on them with `simgrasp eval --data "
        "OUT/images --images OUT/relabel.json:images`. Re-running skips finished images.",
    )
    _add_listed_images(parser, "relabel", "splits.image_test_images")
    parser.add_argument(
        "--candidates",
        type=positive_int,
        required=True,
        help="most candidates verified per image, the stored ones included",
    )
    parser.add_argument(
        "--execution",
        choices=RELABEL_EXECUTIONS,
        default="top-down",
        help="how each candidate is tried: top-down at its geometric grasp point (the "
        "dataset's own, default) or lifted: its rectangle lifted from the image's sensed "
        "depth and executed as a benchmark trial executes a detected rectangle",
    )
    _add_out_and_workers(parser)
    parser.set_defaults(func=relabel_command)


def _register_label_detections(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "label-detections",
        help=command_help("label-detections"),
        description="Run a trained detector on the listed images of a dataset made by "
        "`simgrasp dataset`, execute its first --top rectangles (of those a benchmark policy "
        "returns, above the score threshold or the top-1, the one the benchmark's selection "
        "picks first, then the best-scored) in each image's scene as "
        "`eval --simulate` executes a top-1, and add each to the image's cpos if it held, "
        "cneg if not, after the stored labels; write OUT/images (Cornell layout, listed "
        "images only) and OUT/label_detections.json. Train on them with `simgrasp train "
        "--data OUT/images --images OUT/label_detections.json:images`. Re-running skips "
        "finished images.",
    )
    _add_listed_images(parser, "label", "splits.train_images")
    parser.add_argument(
        "--checkpoint", type=Path, required=True, help="a trained detector checkpoint"
    )
    parser.add_argument(
        "--top",
        type=positive_int,
        default=5,
        help="most detections executed per image, the selection's pick first (default 5)",
    )
    _add_out_and_workers(parser)
    parser.set_defaults(func=label_detections_command)


def dataset_command(args: argparse.Namespace) -> int:
    from simgrasp.datagen.sim_dataset import DatasetConfig, SplitConfig, generate_dataset

    writable_folder(args.out, "--out")  # a new folder, or a dataset to resume
    defaults = DatasetConfig()
    config = dataclasses.replace(
        defaults,
        n_objects=args.objects,
        verification=dataclasses.replace(defaults.verification, max_candidates=args.candidates),
        clutter=dataclasses.replace(defaults.clutter, fraction=args.clutter),
    )
    splits = SplitConfig(args.split_seed, args.object_test_fraction, args.image_test_fraction)
    record = generate_dataset(
        args.out, args.images, args.seed, args.workers, config, splits, log=_print
    )
    totals = record["totals"]
    print(
        f"dataset: {totals['images']} images of {totals['objects']} objects in "
        f"{args.out / 'images'}; {totals['mean_tried_per_image']} candidates tried and "
        f"{totals['mean_positives_per_image']} kept per image; "
        f"settings and splits in {args.out / 'generation.json'}"
    )
    return 0


def relabel_command(args: argparse.Namespace) -> int:
    from simgrasp.datagen.dense_labels import relabel_dataset

    writable_folder(args.out, "--out")
    image_ids = [i for spec in args.images for i in listed_image_ids(spec)]
    record = relabel_dataset(
        args.data,
        image_ids,
        args.candidates,
        args.out,
        args.workers,
        log=_print,
        execution=args.execution,
    )
    totals = record["totals"]
    print(
        f"relabel: {totals['images']} images in {args.out / 'images'}; "
        f"{totals['mean_tried_per_image']} candidates tried and "
        f"{totals['mean_positives_per_image']} kept per image "
        f"(stored: {totals['mean_positives_per_image_stored']}); "
        f"{totals['outcome_changes']} of {totals['stored_labels_rechecked']} stored labels "
        f"changed outcome; settings in {args.out / 'relabel.json'}"
    )
    return 0


def label_detections_command(args: argparse.Namespace) -> int:
    from simgrasp.datagen.detection_labels import label_detections
    from simgrasp.policies.learned import LearnedPolicy
    from simgrasp.policies.registry import load_checkpoint_policy

    writable_folder(args.out, "--out")
    image_ids = [i for spec in args.images for i in listed_image_ids(spec)]
    policy = load_checkpoint_policy(args.checkpoint)
    if not isinstance(policy, LearnedPolicy):
        raise UserError(f"{args.checkpoint} is not a learned detector's checkpoint")
    record = label_detections(
        args.data,
        image_ids,
        args.checkpoint,
        policy.detector,
        args.top,
        args.out,
        args.workers,
        log=_print,
    )
    totals = record["totals"]
    parts = "; ".join(
        f"{kind.replace('_', '-')} images {t['held']} of {t['detections']}"
        for kind, t in (("one_object", totals["one_object"]), ("clutter", totals["clutter"]))
    )
    print(
        f"label-detections: {totals['images']} images in {args.out / 'images'}; "
        f"{totals['held']} of {totals['detections']} detections held ({parts}; the "
        f"selection's pick: {totals['selected_held']} of {totals['selected']}); settings in "
        f"{args.out / 'label_detections.json'}"
    )
    return 0


def _print(line: str) -> None:
    print(line, flush=True)
