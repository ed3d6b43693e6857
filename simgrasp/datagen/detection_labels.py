"""Labels where a detector is confident (``simgrasp label-detections``).

A simulated image verifies about 20 geometric candidates drawn at random; in a clutter image
they are spread over 2 to 6 objects, so most of what a trained detector is confident about
was never tried. Mining those places as negatives punishes good grasps, and leaving them out
of mining (``--unlabelled ignored``) leaves the detector's confident mistakes unpunished
(``results/clutter_pilot``). This module asks the scene instead: it runs a trained detector
on each listed image (its colour and sensed depth, as in training), takes its rectangles as a
benchmark policy returns them (every one above the family's score threshold, the top-1
always), puts first the one the benchmark's selection executes (the paper's rule,
:func:`~simgrasp.grasp.selection.select_grasp`: of those above 0.5, the closest to their
estimated centre, which in a clutter image may lie between objects), then the others best
first, keeps the first ``top``, and executes each one as ``eval --simulate`` executes a top-1
(:func:`~simgrasp.datagen.rectangle_trials.execute_rectangle`: lifted from the sensed
depth, on the object it aims at, the neighbours in place). A rectangle that held is added to
the image's ``cpos``, any other to its ``cneg``, after the stored labels, which are kept as
they are. A retrained detector then learns from its own confident grasps, graspable or not.

Layout of ``OUT``: ``images/`` in the Cornell layout for the listed images only (colour and
depth linked or copied from the dataset, ``cpos``/``cneg`` with the stored labels first,
``info.json`` per image with each executed detection, written last: a re-run skips finished
images), ``images.jsonl`` (every listed image's info, one line each) and
``label_detections.json`` (the source dataset and the SHA-256 of its settings, the checkpoint
and its SHA-256, ``top``, the image list under ``images``, totals, throughput and software;
a re-run must match the two digests and ``top``; it may list other images), so
``--images OUT/label_detections.json:images`` lists them.

Frames: rectangles in the image's pixels ``(x, y, w, h, theta_deg)``.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from simgrasp.data.cornell import (
    MAPPING_FILE,
    CornellDataset,
    corner_lines,
    read_rectangles,
    sample_stem,
)
from simgrasp.datagen.rectangle_trials import execute_rectangle, lifted_rectangles
from simgrasp.datagen.sim_dataset import (
    IMAGE_LOG,
    IMAGES_DIR,
    DatasetConfig,
    ObjectScene,
    dataset_config,
    image_done,
    listed_image_objects,
    open_library,
    read_generation,
    render_view,
    run_image_jobs,
    scene_objects,
    software_versions,
    write_image_info,
)
from simgrasp.errors import UserError
from simgrasp.grasp.rectangle import Detections
from simgrasp.grasp.selection import select_grasp
from simgrasp.output_paths import write_text_atomically
from simgrasp.policies.learned import RectangleDetector

RECORD_FILE = "label_detections.json"
#: Images a detector sees per progress line while detecting.
DETECT_LOG_EVERY = 500


@dataclass(frozen=True)
class LabelDetections:
    """The job of :func:`label_detections`: execute one image's detections and write its
    labels under ``out_images``.

    Attributes:
        seed: the dataset's seed.
        config: the dataset's settings.
        detections: image number -> :class:`SelectionFirst`.
        source_images: the dataset's ``images/`` folder.
        out_images: the labelled ``images/`` folder.
    """

    seed: int
    config: DatasetConfig
    detections: dict[int, SelectionFirst]
    source_images: Path
    out_images: Path

    def progress(self, records: list[dict]) -> str:
        executed = [d for r in records for d in r["detections"]]
        held = sum(d["holds"] for d in executed)
        return f"{held} of {len(executed)} detections held"

    def __call__(self, scene: ObjectScene, image_id: int) -> dict:
        clock = time.perf_counter()
        view = render_view(scene, self.seed, image_id, self.config)
        lift = lifted_rectangles(view, self.source_images, image_id)
        found = self.detections[image_id]
        rects = found.rects
        executed = [
            {
                "rect": [round(float(v), 4) for v in rect],
                "score": round(float(score), 6),
                "selected": k == 0 and found.selected,
                **execute_rectangle(scene, view, lift, rect, self.config),
            }
            for k, (rect, score) in enumerate(zip(rects, found.scores, strict=True))
        ]
        held = np.array([d["holds"] for d in executed], dtype=bool)
        stem = sample_stem(image_id)
        for suffix in ("r.png", "d.tiff"):
            _link_or_copy(
                self.source_images / f"{stem}{suffix}", self.out_images / f"{stem}{suffix}"
            )
        stored = {}
        for kind, added in (("cpos", rects[held]), ("cneg", rects[~held])):
            source = self.source_images / f"{stem}{kind}.txt"
            stored[f"n_{kind}_stored"] = len(read_rectangles(source))
            text = source.read_text() + corner_lines(added)  # the stored lines kept verbatim
            (self.out_images / f"{stem}{kind}.txt").write_text(text)
        info = {
            "image_id": image_id,
            "object": scene.name,
            **stored,
            "detections": executed,
            "wall_s": round(time.perf_counter() - clock, 4),
        }
        write_image_info(self.out_images, image_id, info)
        return info


def _link_or_copy(source: Path, target: Path) -> None:
    """Hard-link ``source`` to ``target`` (the images are large and never rewritten), or copy
    it where the two folders are on different file systems."""
    target.unlink(missing_ok=True)
    try:
        os.link(source, target)
    except OSError:
        shutil.copyfile(source, target)


@dataclass(frozen=True)
class SelectionFirst:
    """An image's detections in the order they are executed: the benchmark selection's pick
    first (when it makes one), then the others best first.

    Attributes:
        rects: ``(K, 5)`` rectangles [px, deg].
        scores: ``(K,)`` their scores.
        selected: the first is the selection's pick (False: no score passed 0.5, so a
            benchmark trial would execute nothing, and the order is by score alone).
    """

    rects: np.ndarray
    scores: np.ndarray
    selected: bool


def selection_first(detections: Detections, top: int) -> SelectionFirst:
    """The first ``top`` of ``detections`` with the rectangle the benchmark's selection
    executes (:func:`~simgrasp.grasp.selection.select_grasp`, the paper's rule without a
    fallback, as in the ``paper`` and ``clutter`` protocols) moved to the front."""
    chosen = select_grasp(detections.rects, detections.scores) if len(detections) else None
    order = np.arange(len(detections))
    if chosen is not None:
        order = np.concatenate([[chosen], np.delete(order, chosen)])
    order = order[:top]
    return SelectionFirst(
        detections.rects[order].copy(), detections.scores[order].copy(), chosen is not None
    )


def detect_images(
    detector: RectangleDetector,
    images_dir: Path,
    image_ids: list[int],
    top: int,
    log: Callable[[str], None] = print,
) -> dict[int, SelectionFirst]:
    """Image number -> :func:`selection_first` of ``detector``'s detections in each of
    ``image_ids`` of the Cornell folder ``images_dir`` (``detector.detect`` on its colour and
    sensed depth, as a benchmark policy calls it)."""
    dataset = CornellDataset(images_dir)
    index_of = {image_id: i for i, image_id in enumerate(dataset.image_ids)}
    found = {}
    for n, image_id in enumerate(image_ids, start=1):
        sample = dataset[index_of[image_id]]
        found[image_id] = selection_first(detector.detect(sample.rgb, sample.depth_m), top)
        if n % DETECT_LOG_EVERY == 0 or n == len(image_ids):
            log(f"label-detections: detected in {n}/{len(image_ids)} images")
    return found


def label_detections(
    dataset_dir: Path,
    image_ids: list[int],
    checkpoint: Path,
    detector: RectangleDetector,
    top: int,
    out_dir: Path,
    workers: int = 1,
    log: Callable[[str], None] = print,
) -> dict:
    """Execute the first ``top`` detections of ``detector`` (loaded from ``checkpoint``),
    the benchmark selection's pick first (:func:`selection_first`), in each of images
    ``image_ids`` of the dataset under ``dataset_dir`` and write the images with the outcomes
    added to their labels into ``out_dir``; returns the ``label_detections.json`` record
    (resumable: finished images are kept)."""
    if top < 1:
        raise UserError(f"--top must be at least 1, got {top}")
    dataset_dir, out_dir = Path(dataset_dir).resolve(), Path(out_dir).resolve()
    generation = read_generation(dataset_dir)
    config, seed = dataset_config(generation), int(generation["settings"]["seed"])
    image_objects = listed_image_objects(generation, image_ids, dataset_dir)
    images = list(image_objects)
    # What an image's labels depend on: the dataset's settings (it is re-rendered from them
    # and its number; a dataset still growing keeps them), the weights and top. A re-run may
    # list other images: those done are kept, and the record lists this run's.
    identity = {
        "source_settings_sha256": hashlib.sha256(
            json.dumps(generation["settings"], sort_keys=True).encode()
        ).hexdigest(),
        "checkpoint_sha256": hashlib.sha256(Path(checkpoint).read_bytes()).hexdigest(),
        "top": top,
    }
    record_path = out_dir / RECORD_FILE
    if record_path.is_file():
        previous = json.loads(record_path.read_text())
        if {k: previous.get(k) for k in identity} != identity:
            raise UserError(
                f"{out_dir} holds detections labelled with other settings or weights "
                f"(see {RECORD_FILE}); choose a new --out"
            )
    source_images, out_images = dataset_dir / IMAGES_DIR, out_dir / IMAGES_DIR
    out_images.mkdir(parents=True, exist_ok=True)
    settings = {
        "source": str(dataset_dir),
        "checkpoint": str(checkpoint),
        **identity,
        "images": images,
    }
    write_text_atomically(record_path, json.dumps(settings, indent=2) + "\n")
    shutil.copyfile(source_images / MAPPING_FILE, out_images / MAPPING_FILE)

    start = time.perf_counter()
    todo = {i: name for i, name in image_objects.items() if not image_done(out_images, i)}
    log(f"label-detections: {len(images) - len(todo)} images already done, {len(todo)} to go")
    detections = detect_images(detector, source_images, list(todo), top, log)
    library = open_library(dataset_dir, seed, config, 1, log)
    job = LabelDetections(seed, config, detections, source_images, out_images)
    run_image_jobs(job, todo, library, config, workers, log, command="label-detections")

    infos = [json.loads((out_images / f"{sample_stem(i)}info.json").read_text()) for i in images]
    write_text_atomically(out_dir / IMAGE_LOG, "".join(json.dumps(info) + "\n" for info in infos))
    record = {
        **settings,
        "totals": detection_totals(infos),
        "throughput": {
            "workers": workers,
            "images_this_run": len(todo),
            "wall_s_this_run": round(time.perf_counter() - start, 1),
        },
        "software": software_versions(),
    }
    write_text_atomically(record_path, json.dumps(record, indent=2) + "\n")
    return record


def detection_totals(infos: list[dict]) -> dict:
    """What the executed detections of images ``infos`` (their ``info.json`` records) came
    to: counts, how many held, how many images had a selection's pick and how many of those
    held, and the failures by reason, over all images and apart for the one-object and the
    clutter images."""

    def totals(part: list[dict]) -> dict:
        executed = [d for info in part for d in info["detections"]]
        failures = Counter(d["failure"] for d in executed if not d["holds"])
        selected = [d for d in executed if d["selected"]]
        return {
            "images": len(part),
            "detections": len(executed),
            "held": sum(d["holds"] for d in executed),
            "selected": len(selected),
            "selected_held": sum(d["holds"] for d in selected),
            "images_with_a_held_detection": sum(
                any(d["holds"] for d in info["detections"]) for info in part
            ),
            "failures": dict(failures.most_common()),
        }

    clutter = [info for info in infos if len(scene_objects(info["object"])) > 1]
    one_object = [info for info in infos if len(scene_objects(info["object"])) == 1]
    return {**totals(infos), "one_object": totals(one_object), "clutter": totals(clutter)}
