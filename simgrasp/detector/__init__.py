"""The oriented anchor box grasp detector (Zhang et al.): model, matching, loss, training,
inference, evaluation and benchmarks. See the README's detector section."""

from simgrasp.detector.ablation import (
    Ablation,
    Budget,
    HeldOutSplit,
    Variant,
    parse_variants,
    run_ablation,
)
from simgrasp.detector.anchors import AnchorGrid, anchor_angles_deg, angle_bin
from simgrasp.detector.backbones import BACKBONES, FEATURE_STRIDES, LIGHT_BACKBONE, build_backbone
from simgrasp.detector.bench_matching import MatchingStats, format_matching_table, matching_table
from simgrasp.detector.bench_speed import SpeedResult, benchmark_detector
from simgrasp.detector.checkpoint import (
    Checkpoint,
    CheckpointError,
    load_checkpoint,
    model_from_checkpoint,
    save_checkpoint,
)
from simgrasp.detector.coding import PAPER_OFFSET_STD, OffsetCoder
from simgrasp.detector.config import DetectorConfig
from simgrasp.detector.crossval import cross_validate
from simgrasp.detector.evaluation import (
    ANGLE_THRESHOLDS_DEG,
    JACCARD_THRESHOLDS,
    EvaluationRow,
    accuracy,
    evaluate,
    format_tables,
    mean_tables,
    paper_tables,
)
from simgrasp.detector.inference import Detections, Detector
from simgrasp.detector.input import INPUT_MODES, centre_crop, make_detector_input, normalise_depth
from simgrasp.detector.loss import LossTerms, detection_loss, hard_negative_mask
from simgrasp.detector.matching import MATCHERS, Match, angle_matching, jaccard_matching
from simgrasp.detector.model import GraspNet
from simgrasp.detector.nms import rotated_nms
from simgrasp.detector.training import PAPER_SCHEDULE, TrainConfig, train
from simgrasp.detector.training_data import TrainingImages

__all__ = [
    "ANGLE_THRESHOLDS_DEG",
    "BACKBONES",
    "FEATURE_STRIDES",
    "INPUT_MODES",
    "JACCARD_THRESHOLDS",
    "LIGHT_BACKBONE",
    "MATCHERS",
    "PAPER_OFFSET_STD",
    "PAPER_SCHEDULE",
    "Ablation",
    "AnchorGrid",
    "Budget",
    "Checkpoint",
    "CheckpointError",
    "Detections",
    "Detector",
    "DetectorConfig",
    "EvaluationRow",
    "GraspNet",
    "HeldOutSplit",
    "LossTerms",
    "Match",
    "MatchingStats",
    "OffsetCoder",
    "SpeedResult",
    "TrainConfig",
    "TrainingImages",
    "Variant",
    "accuracy",
    "anchor_angles_deg",
    "angle_bin",
    "angle_matching",
    "benchmark_detector",
    "build_backbone",
    "centre_crop",
    "cross_validate",
    "detection_loss",
    "evaluate",
    "format_matching_table",
    "format_tables",
    "hard_negative_mask",
    "jaccard_matching",
    "load_checkpoint",
    "make_detector_input",
    "matching_table",
    "mean_tables",
    "model_from_checkpoint",
    "normalise_depth",
    "paper_tables",
    "parse_variants",
    "rotated_nms",
    "run_ablation",
    "save_checkpoint",
    "train",
]
