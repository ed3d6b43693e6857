"""Image-wise and object-wise folds."""

import numpy as np
import pytest

from simgrasp.data import image_wise_folds, make_folds, object_wise_folds
from simgrasp.errors import UserError


def _check_partition(folds, n):
    tests = np.concatenate([f.test for f in folds])
    assert sorted(tests.tolist()) == list(range(n))  # disjoint and complete
    for fold in folds:
        assert set(fold.train) | set(fold.test) == set(range(n))
        assert not set(fold.train) & set(fold.test)


def test_image_wise_folds_partition_and_are_seeded():
    folds = image_wise_folds(23, 5, np.random.default_rng(0))
    _check_partition(folds, 23)
    assert sorted(len(f.test) for f in folds) == [4, 4, 5, 5, 5]
    again = image_wise_folds(23, 5, np.random.default_rng(0))
    assert all(np.array_equal(a.test, b.test) for a, b in zip(folds, again, strict=True))
    other = image_wise_folds(23, 5, np.random.default_rng(1))
    assert not all(np.array_equal(a.test, b.test) for a, b in zip(folds, other, strict=True))


def test_object_wise_folds_keep_objects_together():
    rng = np.random.default_rng(0)
    objects = [f"obj{i}" for i in rng.integers(0, 12, 60)]
    folds = object_wise_folds(objects, 5, np.random.default_rng(0))
    _check_partition(folds, 60)
    for fold in folds:
        train_objects = {objects[i] for i in fold.train}
        test_objects = {objects[i] for i in fold.test}
        assert not train_objects & test_objects


def test_split_errors():
    with pytest.raises(UserError, match="cannot split 3 objects into 5 folds"):
        object_wise_folds(["a", "b", "c", "a"], 5, np.random.default_rng(0))
    with pytest.raises(UserError, match="need the image -> object mapping"):
        object_wise_folds(["a", ""], 2, np.random.default_rng(0))
    with pytest.raises(UserError, match="valid splits: image, object"):
        make_folds("scene", ["a", "b"], 2, np.random.default_rng(0))
