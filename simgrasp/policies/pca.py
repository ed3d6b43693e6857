"""``pca``: a classical baseline with no learning.

Segment the object from the table plane in depth (RANSAC plane fit, points more than
``min_height_m`` above it, largest connected blob in the image), then grasp across the
minor principal axis of the blob's footprint on the table plane, at its centroid.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from simgrasp.camera_model import point_cloud
from simgrasp.grasp.rectangle import Detections, grasp_corners_3d, rectangles_from_corners
from simgrasp.grasp.table_plane import MIN_PLANE_POINTS, PlaneFitConfig, fit_table_plane
from simgrasp.policies.base import NamedPolicy, Policy, View
from simgrasp.policies.registry import no_argument, register_policy


@dataclass(frozen=True)
class PcaConfig:
    """Parameters of the PCA baseline.

    Attributes:
        min_height_m: a point this far above the table plane belongs to the object [m].
        table_fit: the RANSAC table-plane fit.
        band_m: half-width of the band across the centroid whose width the jaws span [m].
        plate_m: finger plate size drawn as the rectangle's height [m].
        min_blob_px: a blob of fewer pixels is noise, not an object (a transparent glass
            leaves a few stray pixels under the Kinect model) [px].
    """

    min_height_m: float = 0.006
    table_fit: PlaneFitConfig = field(default_factory=PlaneFitConfig)
    band_m: float = 0.01
    plate_m: float = 0.02
    min_blob_px: int = 30


def pca_grasp(view: View, rng: np.random.Generator, config: PcaConfig = PcaConfig()) -> Detections:
    """One rectangle across the object's minor axis; none if no object is segmented."""
    points = point_cloud(view.depth_m, view.intrinsics)
    valid = np.all(np.isfinite(points), axis=-1)
    if valid.sum() < MIN_PLANE_POINTS:
        return Detections.empty()
    normal, offset = fit_table_plane(points[valid], rng, config.table_fit)
    height = np.where(valid, points @ normal - offset, -np.inf)
    above = (height > config.min_height_m).astype(np.uint8)
    count, labels, stats, _ = cv2.connectedComponentsWithStats(above, connectivity=8)
    if count < 2:
        return Detections.empty()
    largest = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    if stats[largest, cv2.CC_STAT_AREA] < config.min_blob_px:
        return Detections.empty()
    blob = labels == largest
    object_points = points[blob]
    object_heights = height[blob]

    # Footprint on the table plane, in an orthonormal basis (e1, e2) of the plane.
    e1 = np.cross(normal, [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(normal, e1)
    footprint = np.column_stack([object_points @ e1, object_points @ e2])
    centroid = footprint.mean(axis=0)
    _, _, axes = np.linalg.svd(footprint - centroid, full_matrices=False)
    major, minor = axes[0], axes[1]
    along_major = (footprint - centroid) @ major
    band = np.abs(along_major) < config.band_m
    if band.sum() < 2:  # a blob with a gap at its centroid (a ring seen from above)
        band = np.ones_like(band)
    across = (footprint[band] - centroid) @ minor
    width = float(across.max() - across.min())
    top = float(object_heights[band].max())

    base = centroid[0] * e1 + centroid[1] * e2 + offset * normal
    centre = (
        base + normal * top + minor @ np.stack([e1, e2]) * float((across.max() + across.min()) / 2)
    )
    jaw = minor[0] * e1 + minor[1] * e2
    plate = major[0] * e1 + major[1] * e2
    corners = grasp_corners_3d(centre, jaw, plate, width, config.plate_m)[0]
    rect = rectangles_from_corners(view.intrinsics.project(corners)[None])[0]
    return Detections(rect[None], np.ones(1))


@register_policy("pca")
def make_pca_policy(arg: str | None = None) -> Policy:
    no_argument("pca", arg)
    return NamedPolicy("pca", pca_grasp)
