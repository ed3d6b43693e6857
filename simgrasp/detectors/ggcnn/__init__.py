"""GG-CNN (Morrison, Corke, Leitner 2018): a second detector family, a generative
per-pixel grasp network, on this project's data and metric; its policy adapter is
:mod:`simgrasp.policies.ggcnn`, entered through entry points as an outside package's.

- :mod:`.model` — the network and its settings (:class:`GGCNNConfig`: input mode, size,
  width scale).
- :mod:`.targets` — grasp rectangles -> the Q, cos 2θ, sin 2θ and width maps, and the
  pixels trained on when unlabelled object pixels are ignored.
- :mod:`.inference` — maps -> rectangles (blur, peaks, ``h = w / 2``);
  :class:`GGCNNDetector` with the oriented-anchor detector's ``detect_batch``.
- :mod:`.checkpoint` — the ``simgrasp-ggcnn`` checkpoint file.
- :mod:`.training` — Adam on the summed MSE of the maps, resumable, a log line per epoch.

``simgrasp ggcnn train|eval`` is its command line (:mod:`simgrasp.cli.ggcnn_commands`).
"""

from simgrasp.detectors.ggcnn.checkpoint import (
    GGCNN_FORMAT,
    GGCNNCheckpoint,
    ggcnn_from_checkpoint,
    load_ggcnn_file,
    save_ggcnn_checkpoint,
)
from simgrasp.detectors.ggcnn.inference import (
    MIN_WIDTH_PX,
    GGCNNDetector,
    PeakConfig,
    grasps_from_maps,
    quality_peaks,
)
from simgrasp.detectors.ggcnn.model import GGCNN, GGCNN_INPUT_MODES, MAP_NAMES, GGCNNConfig
from simgrasp.detectors.ggcnn.targets import (
    centre_third,
    grasp_maps,
    rectangle_pixels,
    supervised_pixels,
)
from simgrasp.detectors.ggcnn.training import GGCNNTrainConfig, map_losses, train_ggcnn

__all__ = [
    "GGCNN",
    "GGCNN_FORMAT",
    "GGCNN_INPUT_MODES",
    "MAP_NAMES",
    "MIN_WIDTH_PX",
    "GGCNNCheckpoint",
    "GGCNNConfig",
    "GGCNNDetector",
    "GGCNNTrainConfig",
    "PeakConfig",
    "centre_third",
    "ggcnn_from_checkpoint",
    "grasp_maps",
    "grasps_from_maps",
    "load_ggcnn_file",
    "map_losses",
    "quality_peaks",
    "rectangle_pixels",
    "save_ggcnn_checkpoint",
    "supervised_pixels",
    "train_ggcnn",
]
