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


def test_object_wise_folds_of_clutter_images_never_share_an_object():
    ids = ["a", "b", "c", "d", "a+b", "c+d", "a+c", "b", "d+c"]
    folds = object_wise_folds(ids, 2, np.random.default_rng(3))
    groups = [{ids[i] for i in f.test if "+" not in ids[i]} for f in folds]
    assert sorted(map(sorted, groups)) in ([["a", "b"], ["c", "d"]], [["a", "c"], ["b", "d"]],
                                           [["a", "d"], ["b", "c"]])  # fmt: skip
    for fold in folds:
        train = set().union(*(ids[i].split("+") for i in fold.train))
        test = set().union(*(ids[i].split("+") for i in fold.test))
        assert not train & test
        for i in range(len(ids)):  # trained on exactly when none of its objects is tested
            assert (i in fold.train) == (not set(ids[i].split("+")) & test)
    tested = sorted(np.concatenate([f.test for f in folds]).tolist())
    spanning = [i for i, name in enumerate(ids) if "+" in name and not any(
        set(name.split("+")) <= g for g in groups)]  # fmt: skip
    assert tested == sorted(set(range(len(ids))) - set(spanning))


def test_object_wise_folds_of_single_objects_are_cornells():
    """The folds of one-object images as before clutter images existed: the objects sorted,
    permuted by the generator and dealt, each image following its object."""
    ids = ["mug", "cup", "mug", "pen", "cup", "box", "pen", "box"]
    folds = object_wise_folds(ids, 2, np.random.default_rng(5))
    objects = np.random.default_rng(5).permutation(["box", "cup", "mug", "pen"])
    for fold, group in zip(folds, np.array_split(objects, 2), strict=True):
        assert fold.test.tolist() == [i for i, o in enumerate(ids) if o in group]
        assert fold.train.tolist() == [i for i, o in enumerate(ids) if o not in group]
        assert fold.test.dtype == np.int64 and fold.train.dtype == np.int64


def test_split_errors():
    with pytest.raises(UserError, match="cannot split 3 objects into 5 folds"):
        object_wise_folds(["a", "b", "c", "a"], 5, np.random.default_rng(0))
    with pytest.raises(UserError, match="need the image -> object mapping"):
        object_wise_folds(["a", ""], 2, np.random.default_rng(0))
    with pytest.raises(UserError, match="valid splits: image, object"):
        make_folds("scene", ["a", "b"], 2, np.random.default_rng(0))
