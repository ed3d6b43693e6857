"""Five-fold cross-validation splits the paper's two ways (Section IV.A).

- image-wise: the images are shuffled and dealt into folds;
- object-wise: the objects are shuffled and dealt into folds, and each image follows its
  object, so no object is in both the training and the test set of a fold.

Image-wise folds, and object-wise folds of images of one object each (Cornell's), partition
the images; each :class:`Fold` tests on one and trains on the rest. An image of several
objects (a clutter image of ``simgrasp dataset --clutter``, whose ``z.txt`` id joins its
objects with :data:`OBJECT_SEPARATOR`) is tested in a fold only if all its objects are in
that fold's group, and trained on only in folds that hold none of them: one whose objects
fall in several groups is tested in no fold. The shuffle draws from the
``numpy.random.Generator`` passed in.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from simgrasp.errors import UserError

#: The split kinds, as the CLI names them.
SPLITS = ("image", "object")
#: Joins the objects of an image that shows several (``z.txt``'s id of a clutter image).
OBJECT_SEPARATOR = "+"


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
    """Folds keeping all images of an object together (``object_ids[i]``: image i's object,
    or its objects joined by :data:`OBJECT_SEPARATOR`; see the module docstring)."""
    if any(i == "" for i in object_ids):
        raise UserError("object-wise splits need the image -> object mapping file z.txt")
    shown = [frozenset(i.split(OBJECT_SEPARATOR)) for i in object_ids]
    objects = sorted(frozenset().union(*shown))
    if not 2 <= num_folds <= len(objects):
        raise UserError(
            f"cannot split {len(objects)} objects into {num_folds} folds (need 2..{len(objects)})"
        )
    folds = []
    for index, group in enumerate(np.array_split(rng.permutation(objects), num_folds)):
        members = frozenset(group.tolist())
        test = [i for i, seen in enumerate(shown) if seen <= members]
        train = [i for i, seen in enumerate(shown) if not seen & members]
        folds.append(Fold(index, np.array(train, dtype=np.int64), np.array(test, dtype=np.int64)))
    return tuple(folds)


def make_folds(
    split: str, object_ids: Sequence[str], num_folds: int, rng: np.random.Generator
) -> tuple[Fold, ...]:
    """Folds of ``split`` (one of :data:`SPLITS`) over images whose objects are ``object_ids``."""
    if split == "image":
        return image_wise_folds(len(object_ids), num_folds, rng)
    if split == "object":
        return object_wise_folds(object_ids, num_folds, rng)
    raise UserError(f"unknown split {split!r}; valid splits: {', '.join(SPLITS)}")
