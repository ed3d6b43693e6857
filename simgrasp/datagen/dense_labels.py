"""Denser labels for some of a dataset's images (``simgrasp relabel``).

A dataset verifies at most ``--candidates`` (20) of a view's geometric grasp candidates
(median 476 on ``sim_v4``); the rectangle metric then asks whether the top-1 matches one of
those few. Relabelling re-renders each listed image exactly (it depends on its seed and
number only, :func:`~simgrasp.datagen.sim_dataset.render_view`), draws the dataset's own
candidates again from the image's candidate stream, then up to ``max_candidates`` in all by
drawing more from the same stream, and verifies every one with the same free gripper. The
stored labels are thereby re-derived: a drawn rectangle that differs from the stored one is
an error (the dataset was made by other code or settings), and a stored label whose outcome
changes is counted (``outcome_changes``), so the relabelled set is one physics run.

``execution``: ``top-down`` (the dataset's own: each candidate tried from straight above at
its geometric grasp point) or ``lifted`` (each candidate's rectangle executed as a benchmark
trial executes a detected one: lifted from the image's sensed depth, approach along the
surface normal within the trial's cone, :func:`~simgrasp.datagen.rectangle_trials.
lifted_rectangles`). Lifted labels say which rectangles work *when executed*; the stored
labels' outcome changes then count how often the two executions disagree.

Layout of ``OUT``: ``images/`` in the Cornell layout for the listed images only (colour and
depth copied from the dataset, ``cpos``/``cneg`` with the stored candidates first, ``z.txt``
copied, ``info.json`` per image, written last: a re-run skips finished images), and
``images.jsonl`` (every listed image's info, one line each) and ``relabel.json`` (the
source dataset, the settings, the image list under ``images``, totals, throughput and
software), so ``--images OUT/relabel.json:images`` lists them.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from simgrasp.data.cornell import MAPPING_FILE, read_rectangles, sample_stem, write_rectangles
from simgrasp.datagen.label_verification import (
    draw_candidates,
    verify_candidates,
)
from simgrasp.datagen.rectangle_trials import lifted_rectangles
from simgrasp.datagen.sim_dataset import (
    GENERATION_FILE,
    IMAGE_LOG,
    IMAGES_DIR,
    DatasetConfig,
    ObjectScene,
    dataset_config,
    image_done,
    image_record,
    labelling_progress,
    listed_image_objects,
    open_library,
    read_generation,
    render_view,
    run_image_jobs,
    software_versions,
    write_image_info,
)
from simgrasp.errors import UserError
from simgrasp.grasp.rectangle import wrap_angle_deg
from simgrasp.output_paths import write_text_atomically

RELABEL_FILE = "relabel.json"
#: How a candidate is executed: from straight above at its geometric grasp point (the
#: dataset's own), or its rectangle lifted from the sensed depth as a trial lifts it.
EXECUTIONS = ("top-down", "lifted")
#: A re-drawn candidate must be within this of the stored rectangle (file precision) [px, deg].
RECTANGLE_TOLERANCE = 1e-3


@dataclass(frozen=True)
class RelabelImage:
    """The job of :func:`relabel_dataset`: one image's labels, verified up to
    ``max_candidates``, written under ``out_images``.

    Attributes:
        seed: the dataset's seed.
        config: the dataset's settings (its ``max_candidates``: the stored labels').
        max_candidates: most candidates verified per image after relabelling.
        source_images: the dataset's ``images/`` folder.
        out_images: the relabelled ``images/`` folder.
        execution: one of :data:`EXECUTIONS`.
    """

    seed: int
    config: DatasetConfig
    max_candidates: int
    source_images: Path
    out_images: Path
    execution: str = "top-down"

    def progress(self, records: list[dict]) -> str:
        return labelling_progress(records)

    def __call__(self, scene: ObjectScene, image_id: int) -> dict:
        clock = time.perf_counter()
        view = render_view(scene, self.seed, image_id, self.config)
        n = len(view.grasps)
        stream = view.rngs.candidates
        stored = draw_candidates(n, self.config.verification.max_candidates, stream)
        more = draw_candidates(n, self.max_candidates - len(stored), stream, exclude=stored)
        lift = (
            lifted_rectangles(view, self.source_images, image_id)
            if self.execution == "lifted"
            else None
        )
        labels = verify_candidates(
            scene.gripper_for(view.objects),
            view.poses,
            view.grasps,
            np.concatenate([stored, more]),  # the stored first: they lead both sides
            self.config.verification.opening_margin_m,
            lift,
            view.owners,
            self.config.clutter.neighbour_lift_m,
        )
        again = labels.held[: len(stored)]
        held_before = self._stored_outcomes(image_id, view.grasps.rects[stored], again)
        stem = sample_stem(image_id)
        for suffix in ("r.png", "d.tiff"):
            shutil.copyfile(
                self.source_images / f"{stem}{suffix}", self.out_images / f"{stem}{suffix}"
            )
        write_rectangles(self.out_images / f"{stem}cpos.txt", labels.positives)
        write_rectangles(self.out_images / f"{stem}cneg.txt", labels.negatives)
        info = {
            "image_id": image_id,
            **image_record(scene, view, labels),
            "n_tried_stored": int(len(stored)),
            "n_positive_stored": int(held_before.sum()),
            "outcome_changes": int(np.sum(held_before != again)),
            "wall_s": round(time.perf_counter() - clock, 4),
        }
        write_image_info(self.out_images, image_id, info)
        return info

    def _stored_outcomes(self, image_id: int, tried: np.ndarray, again: np.ndarray) -> np.ndarray:
        """Which of the stored candidates ``tried (N, 5)`` (in the order tried) the dataset
        stored as positives (:func:`stored_outcomes`, ties resolved as ``again (N,)``, their
        re-verified outcomes); raises UserError when the re-drawn rectangles are not the
        stored ones."""
        stem = self.source_images / sample_stem(image_id)
        stored = stored_outcomes(
            tried,
            read_rectangles(Path(f"{stem}cpos.txt")),
            read_rectangles(Path(f"{stem}cneg.txt")),
            prefer=again,
        )
        if stored is None:
            raise UserError(
                f"image {image_id}: the re-drawn candidates are not the stored ones; relabel "
                "with the revision named in the dataset's generation.json (software.git)"
            )
        return stored


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether rectangles ``a (5,)`` and ``b (5,)`` are equal within
    :data:`RECTANGLE_TOLERANCE` (angles modulo 180 deg)."""
    difference = np.abs(a - b)
    difference[4] = abs(float(wrap_angle_deg(a[4] - b[4])))
    return bool(np.all(difference <= RECTANGLE_TOLERANCE))


def stored_outcomes(
    tried: np.ndarray,
    positives: np.ndarray,
    negatives: np.ndarray,
    prefer: np.ndarray | None = None,
) -> np.ndarray | None:
    """Which of the rectangles ``tried (N, 5)`` (in the order tried) a dataset stored as
    positives, given its ``positives`` and ``negatives`` files (each in that order); None
    when they are not an interleaving of ``tried``.

    Near-identical candidates (a box's twin grasps a thousandth of a pixel apart) can make
    the split ambiguous; ``prefer (N,)`` then picks the side (e.g. the re-verified outcome).
    """
    n, n_pos, n_neg = len(tried), len(positives), len(negatives)
    if n != n_pos + n_neg:
        return None
    # reachable[k]: {positives consumed after k rectangles: side of rectangle k - 1}
    reachable: list[dict[int, bool]] = [{0: False}]
    for k in range(n):
        step: dict[int, bool] = {}
        for i in reachable[k]:
            j = k - i
            sides = [
                side
                for side, ok in (
                    (True, i < n_pos and _same(tried[k], positives[i])),
                    (False, j < n_neg and _same(tried[k], negatives[j])),
                )
                if ok
            ]
            if prefer is not None:
                sides.sort(key=lambda side: side != bool(prefer[k]))
            for side in sides:
                step.setdefault(i + side, side)
        if not step:
            return None
        reachable.append(step)
    if n_pos not in reachable[n]:
        return None
    held, i = np.zeros(n, dtype=bool), n_pos
    for k in range(n, 0, -1):
        held[k - 1] = reachable[k][i]
        i -= int(held[k - 1])
    return held


def relabel_dataset(
    dataset_dir: Path,
    image_ids: list[int],
    max_candidates: int,
    out_dir: Path,
    workers: int = 1,
    log: Callable[[str], None] = print,
    execution: str = "top-down",
) -> dict:
    """Relabel images ``image_ids`` of the dataset under ``dataset_dir`` with up to
    ``max_candidates`` verified candidates each, executed as ``execution`` (one of
    :data:`EXECUTIONS`), into ``out_dir``; returns the ``relabel.json`` record (resumable:
    finished images are kept)."""
    if execution not in EXECUTIONS:
        raise UserError(f"execution {execution!r} is not one of {', '.join(EXECUTIONS)}")
    dataset_dir, out_dir = Path(dataset_dir).resolve(), Path(out_dir).resolve()
    generation_path = dataset_dir / GENERATION_FILE
    generation = read_generation(dataset_dir)
    config, seed = dataset_config(generation), int(generation["settings"]["seed"])
    if max_candidates < config.verification.max_candidates:
        raise UserError(
            f"--candidates {max_candidates} is below the dataset's own "
            f"{config.verification.max_candidates}"
        )
    image_objects = listed_image_objects(generation, image_ids, dataset_dir)
    images = list(image_objects)
    settings = {
        "source": str(dataset_dir),
        "source_generation_sha256": hashlib.sha256(generation_path.read_bytes()).hexdigest(),
        "max_candidates": max_candidates,
        "execution": execution,
        "images": images,
    }
    record_path = out_dir / RELABEL_FILE
    if record_path.is_file():
        previous = json.loads(record_path.read_text())
        previous.setdefault("execution", "top-down")  # relabellings from before the option
        if {k: previous.get(k) for k in settings} != settings:
            raise UserError(
                f"{out_dir} holds a relabelling of other images or settings "
                f"(see {RELABEL_FILE}); choose a new --out"
            )
    out_images = out_dir / IMAGES_DIR
    out_images.mkdir(parents=True, exist_ok=True)
    write_text_atomically(record_path, json.dumps(settings, indent=2) + "\n")
    shutil.copyfile(dataset_dir / IMAGES_DIR / MAPPING_FILE, out_images / MAPPING_FILE)

    start = time.perf_counter()
    library = open_library(dataset_dir, seed, config, 1, log)
    todo = {i: name for i, name in image_objects.items() if not image_done(out_images, i)}
    n_todo = len(todo)
    log(f"relabel: {len(images) - n_todo} images already done, {n_todo} to go")
    job = RelabelImage(
        seed, config, max_candidates, dataset_dir / IMAGES_DIR, out_images, execution
    )
    run_image_jobs(job, todo, library, config, workers, log, command="relabel")

    infos = [json.loads((out_images / f"{sample_stem(i)}info.json").read_text()) for i in images]
    write_text_atomically(out_dir / IMAGE_LOG, "".join(json.dumps(info) + "\n" for info in infos))
    n = max(len(infos), 1)
    record = {
        **settings,
        "totals": {
            "images": len(infos),
            "mean_candidates_per_image": round(sum(i["n_candidates"] for i in infos) / n, 2),
            "mean_tried_per_image": round(sum(i["n_tried"] for i in infos) / n, 2),
            "mean_positives_per_image": round(sum(i["n_positive"] for i in infos) / n, 2),
            "mean_positives_per_image_stored": round(
                sum(i["n_positive_stored"] for i in infos) / n, 2
            ),
            "images_without_positives": sum(i["n_positive"] == 0 for i in infos),
            "images_without_positives_stored": sum(i["n_positive_stored"] == 0 for i in infos),
            "stored_labels_rechecked": sum(i["n_tried_stored"] for i in infos),
            "outcome_changes": sum(i["outcome_changes"] for i in infos),
        },
        "throughput": {
            "workers": workers,
            "images_this_run": n_todo,
            "wall_s_this_run": round(time.perf_counter() - start, 1),
        },
        "software": software_versions(),
    }
    write_text_atomically(record_path, json.dumps(record, indent=2) + "\n")
    return record
