"""Measure how the shipped detector's output depends on torch's CPU thread count.

Runs the detector on the head-camera view of four library objects (seeded poses), once with
torch on 1 thread and once on 2, bypassing the policy's thread pin, and prints the largest
difference of any rectangle coordinate or score. Output: detector_threads.txt beside it.

    python scripts/results/reproducibility/detector_threads.py > results/reproducibility/detector_threads.txt
"""

import numpy as np
import torch

from simgrasp.bench.trial import ObjectSession, TrialConfig
from simgrasp.detectors.oriented_anchor.inference import Detector
from simgrasp.objects import load_library
from simgrasp.policies.registry import DEFAULT_CHECKPOINT
from simgrasp.sim.depth_sensor import sense

OBJECTS = ("banana", "pliers", "cup", "glass")


def views() -> list[tuple[np.ndarray, np.ndarray]]:
    out = []
    for name in OBJECTS:
        session = ObjectSession(load_library().get(name), TrialConfig())
        session.world.reset()
        session.world.spawn_object(np.random.default_rng(1))
        frame = session.camera.capture(session.world.data)
        out.append((frame.rgb, sense(frame, session.world, "ideal", np.random.default_rng(2))))
        session.close()
    return out


def outputs(detector: Detector, threads: int, images) -> np.ndarray:
    torch.set_num_threads(threads)
    parts = []
    for rgb, depth_m in images:
        detections = detector.detect(rgb, depth_m)
        parts += [detections.rects.ravel(), detections.scores]
    return np.concatenate(parts)


if __name__ == "__main__":
    detector = Detector.from_checkpoint(DEFAULT_CHECKPOINT)
    images = views()
    one, two = outputs(detector, 1, images), outputs(detector, 2, images)
    same_shape = one.shape == two.shape
    print(f"objects: {', '.join(OBJECTS)}; values compared: {one.size}")
    print(f"bit-identical: {same_shape and bool(np.all(one == two))}")
    if same_shape:
        print(f"largest difference, 1 vs 2 threads: {np.abs(one - two).max():.3e}")
