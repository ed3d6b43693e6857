"""Five-fold cross-validation splits the paper's two ways (Section IV.A).

- image-wise: the images are shuffled and dealt into folds;
- object-wise: the objects are shuffled and dealt into folds, and each image follows its
  object, so no object is in both the training and the test set of a fold.

Folds partition the images; each :class:`Fold` tests on one and trains on the rest. The
shuffle draws from the ``numpy.random.Generator`` passed in.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from simgrasp.errors import UserError

#: The split kinds, as the CLI names them.
SPLITS = ("image", "object")


@dataclass(frozen=True)
class Fold:
    """One cross-validation fold: sample indices ``(n,) int64`` to train and test on."""

    index: int
    train: np.ndarray
    test: np.ndarray


def _folds_from_groups(groups: list[np.ndarray], num_images: int) -> tuple[Fold, ...]:
    everything = np.arange(num_images)
    return tuple(
        Fold(i, np.setdiff1d(everything, test), np.sort(test)) for i, test in enumerate(groups)
    )


def image_wise_folds(num_images: int, num_folds: int, rng: np.random.Generator) -> tuple[Fold, ...]:
    """Folds of a seeded random split of ``num_images`` images."""
    if not 2 <= num_folds <= num_images:
        raise UserError(
            f"cannot split {num_images} images into {num_folds} folds (need 2..{num_images})"
        )
    return _folds_from_groups(np.array_split(rng.permutation(num_images), num_folds), num_images)


def object_wise_folds(
    object_ids: Sequence[str], num_folds: int, rng: np.random.Generator
) -> tuple[Fold, ...]:
    """Folds keeping all images of an object together (``object_ids[i]``: image i's object)."""
    ids = np.asarray(object_ids, dtype=str)
    if np.any(ids == ""):
        raise UserError("object-wise splits need the image -> object mapping file z.txt")
    objects = np.unique(ids)
    if not 2 <= num_folds <= len(objects):
        raise UserError(
            f"cannot split {len(objects)} objects into {num_folds} folds (need 2..{len(objects)})"
        )
    groups = np.array_split(rng.permutation(objects), num_folds)
    return _folds_from_groups([np.flatnonzero(np.isin(ids, g)) for g in groups], len(ids))


def make_folds(
    split: str, object_ids: Sequence[str], num_folds: int, rng: np.random.Generator
) -> tuple[Fold, ...]:
    """Folds of ``split`` (one of :data:`SPLITS`) over images whose objects are ``object_ids``."""
    if split == "image":
        return image_wise_folds(len(object_ids), num_folds, rng)
    if split == "object":
        return object_wise_folds(object_ids, num_folds, rng)
    raise UserError(f"unknown split {split!r}; valid splits: {', '.join(SPLITS)}")
