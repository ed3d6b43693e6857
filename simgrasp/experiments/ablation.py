"""The paper's Table II ablation: input (RGB / RGD), feature map (C4 / C5) and anchors per cell
(k), each variant trained on the same images with the same budget and scored on held-out
splits.

A variant is named ``<input>-<feature>-k<k>`` (``rgd-c4-k4``); everything else (backbone,
input size, anchors' scale, normalisation) comes from one base :class:`DetectorConfig`. The
default list changes one thing at a time from the base ``rgd-c4-k4`` (the shipped detector's
settings); ``paper`` names the four rows of the paper's Table II, which change two things at
once (``rgb-c5-k6`` against ``rgd-c5-k6`` against ``rgd-c4-k6`` against ``rgd-c4-k4``).

Equal budgets: every variant trains the same number of optimiser steps on the same images
with the same :class:`TrainConfig` (seed, batch size, learning-rate schedule, augmentation).
The paper gave RGB its own learning rate (0.001 against 0.002); :func:`equal_schedule` pins
the base's schedule for every variant unless the paper's per-input rates are asked for.

Writes, under ``out_dir``, per variant ``<variant>.pt`` (checkpoint), ``<variant>.log.jsonl``
(training log, one line per step) and ``<variant>.<split>.rows.jsonl`` (evaluation rows per
test split); and :data:`TABLE_JSON` / :data:`TABLE_MD`. Resuming skips a variant whose
checkpoint holds the whole budget and whose rows exist, and continues a half-trained one
from its last checkpoint (the log is cut back to that checkpoint's step first).
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

import numpy as np
import torch

from simgrasp.data.cornell import CornellDataset
from simgrasp.detectors.common.evaluation import EvaluationRow, evaluate, paper_tables
from simgrasp.detectors.common.input import INPUT_MODES
from simgrasp.detectors.oriented_anchor.checkpoint import (
    Checkpoint,
    load_checkpoint,
    model_from_checkpoint,
)
from simgrasp.detectors.oriented_anchor.config import DetectorConfig
from simgrasp.detectors.oriented_anchor.inference import Detector
from simgrasp.detectors.oriented_anchor.training import Progress, TrainConfig, train
from simgrasp.errors import UserError
from simgrasp.output_paths import write_text_atomically

TABLE_JSON = "table2.json"
TABLE_MD = "table2.md"

#: The base variant: the shipped detector's input, feature and k.
BASE = "rgd-c4-k4"
#: One change at a time from :data:`BASE` (RGB vs RGD, C4 vs C5, k = 4 vs 6).
ONE_FACTOR = ("rgd-c4-k4", "rgb-c4-k4", "rgd-c5-k4", "rgd-c4-k6")
#: The rows of the paper's Table II, in its order.
PAPER_ROWS = ("rgb-c5-k6", "rgd-c5-k6", "rgd-c4-k6", "rgd-c4-k4")
#: Names that stand for several variants (or one) in a ``--variants`` list.
VARIANT_SETS: dict[str, tuple[str, ...]] = {
    "default": ONE_FACTOR,
    "paper": PAPER_ROWS,
    "base": (BASE,),
}
#: The fields a variant sets; every other field is the base's.
VARIANT_FIELDS = ("input_mode", "feature", "k")

_NAME = re.compile(r"^(?P<input>[a-z]+)-(?P<feature>c[0-9]+)-k(?P<k>[0-9]+)$")
_SPLIT_NAME = re.compile(r"^[A-Za-z0-9_]+$")


@dataclass(frozen=True)
class Variant:
    """One row of the ablation: what it changes in the base detector config."""

    input_mode: str
    feature: str
    k: int

    @property
    def name(self) -> str:
        """``<input>-<feature>-k<k>``, also its files' stem."""
        return f"{self.input_mode}-{self.feature}-k{self.k}"

    def config(self, base: DetectorConfig) -> DetectorConfig:
        """``base`` with this variant's input mode, feature and k (validated there)."""
        return replace(base, input_mode=self.input_mode, feature=self.feature, k=self.k)


def parse_variant(name: str) -> Variant:
    """The variant named ``<input>-<feature>-k<k>``; :class:`UserError` for anything else."""
    match = _NAME.match(name)
    if match is None or match["input"] not in INPUT_MODES:
        raise UserError(
            f"unknown variant {name!r}: name it <input>-<feature>-k<k> with input one of "
            f"{', '.join(INPUT_MODES)} (e.g. {BASE}), or use one of {', '.join(VARIANT_SETS)}"
        )
    return Variant(match["input"], match["feature"], int(match["k"]))


def parse_variants(spec: str) -> tuple[Variant, ...]:
    """The variants of a comma list of names and set names (:data:`VARIANT_SETS`), in order,
    each once."""
    names: list[str] = []
    for part in (p.strip() for p in spec.split(",")):
        for name in VARIANT_SETS.get(part, (part,)):
            if name not in names:
                names.append(name)
    if not names or "" in names:
        raise UserError(f"--variants {spec!r}: give a comma list such as {','.join(ONE_FACTOR)}")
    return tuple(parse_variant(name) for name in names)


def differences(config: DetectorConfig, base: DetectorConfig) -> dict[str, object]:
    """The fields in which ``config`` differs from ``base``, with ``config``'s values."""
    return {
        f.name: getattr(config, f.name)
        for f in fields(DetectorConfig)
        if getattr(config, f.name) != getattr(base, f.name)
    }


@dataclass(frozen=True)
class Budget:
    """The training every variant gets.

    Attributes:
        steps: optimiser steps.
        batch_size: images per step.
        train_images: images trained on.
    """

    steps: int
    batch_size: int
    train_images: int

    def __post_init__(self) -> None:
        if self.steps < 1 or self.batch_size < 1 or self.train_images < 1:
            raise UserError(
                f"the training budget needs at least 1 step, batch and image; got {self.steps} "
                f"steps of {self.batch_size} on {self.train_images} images"
            )

    @classmethod
    def from_epochs(cls, epochs: int, batch_size: int, train_images: int) -> Budget:
        """``epochs`` whole passes over ``train_images`` (the last batch of each may be short)."""
        return cls(epochs * math.ceil(train_images / batch_size), batch_size, train_images)

    @property
    def steps_per_epoch(self) -> int:
        return math.ceil(self.train_images / self.batch_size)

    @property
    def epochs(self) -> float:
        """Passes over the training images (fractional when ``steps`` ends inside one)."""
        return self.steps / self.steps_per_epoch

    def train_config(self, template: TrainConfig) -> TrainConfig:
        """``template`` with this budget's batch size, epochs and step limit."""
        return replace(
            template,
            batch_size=self.batch_size,
            epochs=math.ceil(self.steps / self.steps_per_epoch),
            max_steps=self.steps,
        )

    def to_dict(self) -> dict:
        return asdict(self) | {"steps_per_epoch": self.steps_per_epoch, "epochs": self.epochs}


def equal_schedule(template: TrainConfig, base: DetectorConfig) -> TrainConfig:
    """``template`` with its learning rate and decay fixed (the base input mode's paper values
    where it leaves them to the input mode), so that every variant gets the same schedule."""
    lr, decay = template.schedule(base.input_mode)
    return replace(template, learning_rate=lr, lr_decay=decay)


@dataclass(frozen=True)
class Ablation:
    """What one ablation run trains and scores.

    Attributes:
        variants: the rows, in order.
        base: the detector config the variants change.
        train_config: every variant's training settings (budget included, see
            :meth:`Budget.train_config`).
        budget: the steps, batch size and images it stands for.
    """

    variants: tuple[Variant, ...]
    base: DetectorConfig
    train_config: TrainConfig
    budget: Budget

    def __post_init__(self) -> None:
        if not self.variants:
            raise UserError("an ablation needs at least one variant")
        for variant in self.variants:
            variant.config(self.base)  # an impossible variant fails before any training


@dataclass(frozen=True)
class HeldOutSplit:
    """A held-out split: its name (in file names and tables) and its dataset indices."""

    name: str
    indices: tuple[int, ...]

    def __post_init__(self) -> None:
        if not _SPLIT_NAME.match(self.name):
            raise UserError(
                f"test split name {self.name!r}: use letters, digits and _ (e.g. image, object)"
            )
        if not self.indices:
            raise UserError(f"test split {self.name!r} lists no images")


def checkpoint_path(out_dir: Path, variant: Variant) -> Path:
    return Path(out_dir) / f"{variant.name}.pt"


def log_path(out_dir: Path, variant: Variant) -> Path:
    return Path(out_dir) / f"{variant.name}.log.jsonl"


def rows_path(out_dir: Path, variant: Variant, split: str) -> Path:
    return Path(out_dir) / f"{variant.name}.{split}.rows.jsonl"


def output_paths(out_dir: Path, variants: Sequence[Variant], splits: Sequence[str]) -> list[Path]:
    """Every file a run of ``variants`` on ``splits`` writes under ``out_dir``."""
    paths = []
    for variant in variants:
        paths += [checkpoint_path(out_dir, variant), log_path(out_dir, variant)]
        paths += [rows_path(out_dir, variant, split) for split in splits]
    return paths + [Path(out_dir) / TABLE_JSON, Path(out_dir) / TABLE_MD]


def refuse_existing(out_dir: Path, variants: Sequence[Variant], splits: Sequence[str]) -> None:
    """:class:`UserError` if ``out_dir`` holds any file this run would write."""
    existing = [p for p in output_paths(out_dir, variants, splits) if p.exists()]
    if existing:
        more = f" and {len(existing) - 1} more outputs" if len(existing) > 1 else ""
        raise UserError(
            f"{existing[0]}{more} already exist from an earlier run; add --resume to continue "
            "it, or choose another --out"
        )


def read_log(path: Path) -> list[dict]:
    """The rows of a training log (none if the file does not exist)."""
    if not path.is_file():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def cut_log(path: Path, steps: int) -> None:
    """Keep only the rows of steps ``0 .. steps - 1`` (those a checkpoint at ``steps`` holds),
    so that a resumed run's log has each step once; no rows: the file is removed."""
    rows = read_log(path)
    kept = [row for row in rows if row["step"] < steps]
    if not kept:
        path.unlink(missing_ok=True)
    elif len(kept) < len(rows):
        write_text_atomically(path, "".join(json.dumps(row) + "\n" for row in kept))


def training_summary(rows: Sequence[dict], steps_per_epoch: int) -> dict:
    """Steps, training time and final loss of a training log's rows.

    Returns:
        ``steps``; ``train_s``: the steps' summed wall time [s] (None for a log without
        ``step_ms``); ``s_per_step``: the median step [s]; ``final_loss``: the mean loss of
        the last ``steps_per_epoch`` steps; ``last_loss``: the last step's loss.
    """
    if not rows:
        return dict.fromkeys(("train_s", "s_per_step", "final_loss", "last_loss")) | {"steps": 0}
    times = [row["step_ms"] for row in rows if "step_ms" in row]
    timed = len(times) == len(rows)
    return {
        "steps": len(rows),
        "train_s": float(np.sum(times)) / 1e3 if timed else None,
        "s_per_step": float(np.median(times)) / 1e3 if timed else None,
        "final_loss": float(np.mean([row["loss"] for row in rows[-steps_per_epoch:]])),
        "last_loss": float(rows[-1]["loss"]),
    }


def _check_checkpoint(
    path: Path, checkpoint: Checkpoint, config: DetectorConfig, ablation: Ablation, data: str
) -> int:
    """The step ``checkpoint`` holds; :class:`UserError` if another run wrote it."""
    metadata = checkpoint.metadata
    recorded = dict(metadata.get("train_config", {}))
    wanted = asdict(ablation.train_config)
    # How often it saves and a wall-time budget (absent from checkpoints written before
    # --max-minutes) change where a run stops or saves, not what a step computes.
    for settings in (recorded, wanted):
        for key in ("checkpoint_every_epochs", "max_minutes"):
            settings.pop(key, None)
    step = int(metadata.get("step", -1))
    problem = None
    if checkpoint.config != config:
        problem = f"its detector config is {checkpoint.config}, not {config}"
    elif recorded != wanted:
        changed = sorted(k for k in wanted if recorded.get(k) != wanted[k])
        problem = f"its training settings differ in {', '.join(changed)}"
    elif metadata.get("num_train_images") != ablation.budget.train_images:
        problem = f"it was trained on {metadata.get('num_train_images')} images"
    elif Path(str(metadata.get("data"))).resolve() != Path(data).resolve():
        problem = f"it was trained on {metadata.get('data')}"
    elif not 0 <= step <= ablation.budget.steps:
        problem = f"it holds step {step}, outside the budget of {ablation.budget.steps}"
    if problem is not None:
        raise UserError(
            f"cannot resume {path}: {problem}; rerun with the options of the run that wrote "
            "it, or choose another --out"
        )
    return step


def _write_rows(path: Path, rows: Sequence[EvaluationRow]) -> None:
    write_text_atomically(path, "".join(json.dumps(r.to_dict()) + "\n" for r in rows))


def _read_rows(path: Path, dataset: CornellDataset, split: HeldOutSplit) -> list[EvaluationRow]:
    """The rows stored at ``path``; :class:`UserError` if they score other images."""
    rows = [EvaluationRow.from_dict(d) for d in read_log(path)]
    wanted = [dataset.image_ids[i] for i in split.indices]
    if [r.image_id for r in rows] != wanted:
        raise UserError(
            f"{path} scores other images than test split {split.name!r} ({len(rows)} rows "
            f"against {len(wanted)} images); remove it to re-evaluate, or choose another --out"
        )
    return rows


#: Called with one line of progress (which variant, what is done to it).
Report = Callable[[str], None]


def _train_variant(
    dataset: CornellDataset,
    train_indices: Sequence[int],
    variant: Variant,
    ablation: Ablation,
    out_dir: Path,
    device: torch.device | str,
    pretrained: Path | None,
    progress: Progress | None,
    report: Report,
) -> tuple[Checkpoint, bool]:
    """Train ``variant`` up to the budget (resuming its checkpoint if there is one); return
    the last checkpoint and whether any step was trained now."""
    config = variant.config(ablation.base)
    path, log = checkpoint_path(out_dir, variant), log_path(out_dir, variant)
    steps = ablation.budget.steps
    resume = None
    if path.is_file():
        checkpoint = load_checkpoint(path)
        done = _check_checkpoint(path, checkpoint, config, ablation, str(dataset.root))
        cut_log(log, done)
        if done == steps:
            return checkpoint, False
        report(f"{variant.name}: resuming at step {done} of {steps}")
        resume = path
    else:
        log.unlink(missing_ok=True)  # steps of a run stopped before its first checkpoint
        report(f"{variant.name}: training {steps} steps")
    checkpoint = train(
        dataset,
        train_indices,
        config,
        ablation.train_config,
        path,
        log_path=log,
        resume=resume,
        pretrained=pretrained,
        device=device,
        progress=progress,
    )
    return checkpoint, True


def _score_variant(
    dataset: CornellDataset,
    checkpoint: Checkpoint,
    variant: Variant,
    tests: Sequence[HeldOutSplit],
    out_dir: Path,
    device: torch.device | str,
    reuse_rows: bool,
    report: Report,
) -> dict[str, dict]:
    """Per split ``{"images": n, "tables": paper_tables}``, from stored rows where
    ``reuse_rows`` and they exist, else evaluated now (and stored)."""
    detector: Detector | None = None
    scored = {}
    for split in tests:
        path = rows_path(out_dir, variant, split.name)
        if reuse_rows and path.is_file():
            rows = _read_rows(path, dataset, split)
        else:
            if detector is None:
                detector = Detector(model_from_checkpoint(checkpoint), device)
            rows = evaluate(detector, dataset, split.indices)
            _write_rows(path, rows)
        tables = paper_tables(rows)
        scored[split.name] = {"images": len(rows), "tables": tables}
        report(
            f"{variant.name}: {split.name} split, {len(rows)} images: "
            f"{100 * tables['jaccard']['0.25']:.1f} % at Jaccard 0.25, "
            f"{100 * tables['angle']['10']:.1f} % at angle 10 deg"
        )
    return scored


def _schedule(train_config: TrainConfig, input_mode: str) -> dict[str, float]:
    lr, decay = train_config.schedule(input_mode)
    return {"learning_rate": lr, "lr_decay": decay}


def run_ablation(
    dataset: CornellDataset,
    train_indices: Sequence[int],
    tests: Sequence[HeldOutSplit],
    ablation: Ablation,
    out_dir: Path,
    resume: bool = False,
    device: torch.device | str = "cpu",
    pretrained: Path | None = None,
    progress: Progress | None = None,
    report: Report = lambda line: None,
    provenance: Mapping[str, object] | None = None,
) -> dict:
    """Train and score every variant; write :data:`TABLE_JSON` and :data:`TABLE_MD`; return
    the JSON's dict.

    Args:
        train_indices: the dataset indices every variant trains on.
        tests: the held-out splits every variant is scored on.
        resume: continue the run in ``out_dir``; without it, existing outputs are refused.
        progress: called per epoch by :func:`~simgrasp.detectors.oriented_anchor.training.train`.
        report: called with one line per variant event (trained, skipped, scored).
        provenance: extra header facts for both files (machine, revision, device, the
            options that selected the images).
    """
    out_dir = Path(out_dir)
    if len(train_indices) != ablation.budget.train_images:
        raise UserError(
            f"the budget is for {ablation.budget.train_images} training images, "
            f"not {len(train_indices)}"
        )
    names = [t.name for t in tests]
    if not tests or len(set(names)) != len(names):
        raise UserError(f"give one or more test splits with distinct names, got {names}")
    if not resume:
        refuse_existing(out_dir, ablation.variants, names)
    out_dir.mkdir(parents=True, exist_ok=True)
    results = {}
    for number, variant in enumerate(ablation.variants, 1):
        report(f"[{number}/{len(ablation.variants)}] {variant.name}")
        checkpoint, trained = _train_variant(
            dataset, train_indices, variant, ablation, out_dir, device, pretrained,
            progress, report,
        )  # fmt: skip
        if not trained:
            report(f"{variant.name}: checkpoint complete ({ablation.budget.steps} steps), kept")
        scored = _score_variant(
            dataset, checkpoint, variant, tests, out_dir, device, not trained, report
        )
        config = variant.config(ablation.base)
        training = training_summary(
            read_log(log_path(out_dir, variant)), ablation.budget.steps_per_epoch
        )
        results[variant.name] = {
            "config": config.to_dict(),
            "differs_from_base": differences(config, ablation.base),
            "budget_steps": ablation.budget.steps,
            "schedule": _schedule(ablation.train_config, config.input_mode),
            "training": training,
            "tests": scored,
        }
    result = {
        "data": str(dataset.root),
        "base": ablation.base.to_dict(),
        "budget": ablation.budget.to_dict(),
        "train_config": asdict(ablation.train_config),
        "tests": {t.name: len(t.indices) for t in tests},
        **dict(provenance or {}),
        "variants": results,
    }
    write_text_atomically(out_dir / TABLE_JSON, json.dumps(result, indent=2))
    write_text_atomically(out_dir / TABLE_MD, format_markdown(result))
    return result


def _percent(value: float | None) -> str:
    return "–" if value is None or math.isnan(value) else f"{100 * value:.1f}"


def _seconds(value: float | None) -> str:
    return "–" if value is None else f"{value:.1f}"


def format_markdown(result: dict) -> str:
    """``table2.md``: a header naming data, budget, machine and revision, then one row per
    variant with, per split, the accuracy at Jaccard 0.25 (angle < 30 deg) and at angle
    < 10 deg (Jaccard > 0.25), in %, and the training time [s]."""
    budget, schedule = result["budget"], result["train_config"]
    splits = list(result["tests"])
    rates = {
        name: f"{row['schedule']['learning_rate']:g} with inverse-time decay "
        f"{row['schedule']['lr_decay']:g} per step"
        for name, row in result["variants"].items()
    }
    if len(set(rates.values())) == 1:
        rates_text = f"lr {next(iter(rates.values()))}"
    else:
        rates_text = "lr per input mode: " + "; ".join(f"{n} {r}" for n, r in rates.items())
    lines = [
        "# Table II ablation: input, feature map, anchors per cell",
        "",
        f"- data: {result['data']}, {budget['train_images']} training images "
        f"({result.get('train_images_spec') or 'all'}); test: "
        + ", ".join(f"{s} {n} images" for s, n in result["tests"].items()),
        f"- budget, every variant: {budget['steps']} steps = {budget['epochs']:g} epoch(s) of "
        f"{budget['steps_per_epoch']} steps, batch {budget['batch_size']}, seed "
        f"{schedule['seed']}, {rates_text}, "
        f"augmentation {'on' if schedule['augment'] else 'off'}, {schedule['matching']} matching",
        f"- base: {result['base']['backbone']}, {result['base']['input_size_px']} px input",
        f"- machine: {result.get('machine', 'unknown')}; device: {result.get('device', '?')}; "
        f"revision: {result.get('revision') or 'unknown'}",
        "",
    ]
    header = ["variant", "changed"]
    for split in splits:
        header += [f"{split} J>0.25 (%)", f"{split} angle<10° (%)"]
    header += ["train time (s)", "s/step", "final loss"]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for name, row in result["variants"].items():
        changed = ", ".join(f"{k}={v}" for k, v in row["differs_from_base"].items()) or "base"
        cells = [name, changed]
        for split in splits:
            tables = row["tests"][split]["tables"]
            cells += [_percent(tables["jaccard"]["0.25"]), _percent(tables["angle"]["10"])]
        training = row["training"]
        per_step = training["s_per_step"]
        final = training["final_loss"]
        cells += [
            _seconds(training["train_s"]),
            "–" if per_step is None else f"{per_step:.2f}",
            "–" if final is None else f"{final:.3f}",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    lines += [
        "",
        "J>0.25: top-1 correct at Jaccard > 0.25 and angle < 30° (Table III's 0.25 column); "
        "angle<10°: at angle < 10° and Jaccard > 0.25 (Table IV's 10° column). Train time: "
        "the logged steps' summed wall time; final loss: mean of the last epoch's steps.",
    ]
    return "\n".join(lines) + "\n"
