"""Grasp datasets in the Cornell layout: reading, writing, splits, augmentation."""

from simgrasp.data.augment import (
    AugmentConfig,
    apply_transform,
    augment,
    crop_transform,
    random_crop_transform,
)
from simgrasp.data.cornell import (
    CornellDataset,
    CornellSample,
    read_object_mapping,
    read_pcd_depth,
    read_rectangles,
    write_rectangles,
    write_sample,
)
from simgrasp.data.splits import SPLITS, Fold, image_wise_folds, make_folds, object_wise_folds
from simgrasp.data.synthetic import BarScene, draw_bar, write_bar_dataset

__all__ = [
    "SPLITS",
    "AugmentConfig",
    "BarScene",
    "CornellDataset",
    "CornellSample",
    "Fold",
    "apply_transform",
    "augment",
    "crop_transform",
    "draw_bar",
    "image_wise_folds",
    "make_folds",
    "object_wise_folds",
    "random_crop_transform",
    "read_object_mapping",
    "read_pcd_depth",
    "read_rectangles",
    "write_bar_dataset",
    "write_rectangles",
    "write_sample",
]
