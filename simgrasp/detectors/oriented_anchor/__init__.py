"""The oriented anchor box grasp detector (Zhang et al.): anchors, Angle Matching, the
offset coding, hard negative mining, the network, its training, checkpoint and inference.

What it shares with the other learned families (input preparation, the checkpoint file,
held-out evaluation) is :mod:`simgrasp.detectors.common`; the paper-table experiments
(ablation, cross-validation, speed and matching benches) are :mod:`simgrasp.experiments`.
"""

from simgrasp.detectors.oriented_anchor.anchors import AnchorGrid, anchor_angles_deg, angle_bin
from simgrasp.detectors.oriented_anchor.backbones import (
    BACKBONES,
    FEATURE_STRIDES,
    LIGHT_BACKBONE,
    build_backbone,
)
from simgrasp.detectors.oriented_anchor.checkpoint import (
    Checkpoint,
    load_checkpoint,
    model_from_checkpoint,
    save_checkpoint,
)
from simgrasp.detectors.oriented_anchor.coding import PAPER_OFFSET_STD, OffsetCoder
from simgrasp.detectors.oriented_anchor.config import DetectorConfig
from simgrasp.detectors.oriented_anchor.inference import Detections, Detector
from simgrasp.detectors.oriented_anchor.loss import LossTerms, detection_loss, hard_negative_mask
from simgrasp.detectors.oriented_anchor.matching import (
    MATCHERS,
    Match,
    angle_matching,
    jaccard_matching,
)
from simgrasp.detectors.oriented_anchor.model import GraspNet
from simgrasp.detectors.oriented_anchor.nms import rotated_nms
from simgrasp.detectors.oriented_anchor.training import PAPER_SCHEDULE, TrainConfig, train

__all__ = [
    "BACKBONES",
    "FEATURE_STRIDES",
    "LIGHT_BACKBONE",
    "MATCHERS",
    "PAPER_OFFSET_STD",
    "PAPER_SCHEDULE",
    "AnchorGrid",
    "Checkpoint",
    "Detections",
    "Detector",
    "DetectorConfig",
    "GraspNet",
    "LossTerms",
    "Match",
    "OffsetCoder",
    "TrainConfig",
    "anchor_angles_deg",
    "angle_bin",
    "angle_matching",
    "build_backbone",
    "detection_loss",
    "hard_negative_mask",
    "jaccard_matching",
    "load_checkpoint",
    "model_from_checkpoint",
    "rotated_nms",
    "save_checkpoint",
    "train",
]
