"""Ground-truth grasp rectangles of a view, from the object's mesh in its actual pose.

Two stages:

1. :func:`object_grasp_candidates` (once per object, object frame): antipodal contact pairs
   from
    :mod:`simgrasp.groundtruth.antipodal`, each with the height of the object's top surface above
   its centre and whether the fingers, open beside the contacts, would come down on the object
   (a vertical ray cast beside each contact, at the plate's edges); the top is the highest
   surface over the footprint between the contacts. Then the top-down grasps of the plates
   closing across the object's height profile (:mod:`simgrasp.groundtruth.plate_grasps`), which need
   no facing normals: a bar squeezed at a slant, a ring across its diameter, both handles of
   pliers at once.
2. :func:`ground_truth_rectangles` (per view, world and image frames): the candidates in the
   object's pose, kept if the jaw axis is near horizontal, the pads reach the contacts from
   above without the fingertips touching the table, and the grasp's top point is visible;
   then projected into the image as rectangles ``(x, y, w, h, theta)``.
   :func:`ground_truth_grasps` returns the same rectangles with the 3D grasp of each, for
   checking them by simulated grasp trials (:mod:`simgrasp.datagen.label_verification`).

These rectangles are what the oracle policy returns, what Det./Tr. is judged against, and
(later) the detector's training labels.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import trimesh

from simgrasp.camera_model import CameraFrame
from simgrasp.grasp.rectangle import grasp_corners_3d, jaw_axis, rectangles_from_corners
from simgrasp.groundtruth.antipodal import sample_antipodal_grasps
from simgrasp.groundtruth.plate_grasps import PlateGeometry, highest_surface_z, sample_plate_grasps


@dataclass(frozen=True)
class LabelConfig:
    """Geometry of acceptable ground-truth grasps.

    Attributes:
        n_samples: surface points the antipodal sampler starts from.
        n_plate_lines: closing lines the plate model draws across the object's footprint.
        max_width_m: widest object part the gripper may close on [m] (the executed opening
            adds a 2 cm margin and is clamped to the gripper's 0.11 m, which leaves at least
            5 mm beside each contact).
        friction_coef: friction coefficient for the antipodal cone (conservative).
        max_jaw_tilt_deg: jaw axis may tilt this far from horizontal [deg].
        finger_reach_m: the pad centre may go this far below the grasp's top surface [m].
        min_centre_height_m: the contacts' centre must be this far above the table [m].
        finger_clearance_m: how far beyond each contact the open finger reaches as it comes
            down [m]: half the opening margin (1 cm) plus the finger's thickness (12 mm).
        plate_m: finger plate size, drawn as the rectangle's height h [m].
        visible_tolerance_m: the top point counts as visible unless the depth image shows
            something nearer than it by more than this [m].
    """

    n_samples: int = 800
    n_plate_lines: int = 1500
    max_width_m: float = 0.10
    friction_coef: float = 0.4
    max_jaw_tilt_deg: float = 20.0
    finger_reach_m: float = 0.04
    min_centre_height_m: float = 0.004
    finger_clearance_m: float = 0.022
    plate_m: float = 0.02
    visible_tolerance_m: float = 0.01


@dataclass(frozen=True)
class ObjectGraspCandidates:
    """Antipodal grasps of one object in its object frame (z up in the resting pose).

    Attributes:
        centre: ``(K, 3)`` midpoint of the two contacts [m].
        axis: ``(K, 3)`` unit jaw axis (contact a -> contact b).
        width_m: ``(K,)`` distance between the contacts [m].
        quality: ``(K,)`` antipodal quality in ``[0, 1]`` (1 = normals along the axis).
        top_z: ``(K,)`` height [m] of the object's highest surface over the footprint the
            fingers straddle (between the contacts, one plate wide), relative to the centre.
        clear: ``(K,)`` True if the open fingers come down beside the contacts freely.
    """

    centre: np.ndarray
    axis: np.ndarray
    width_m: np.ndarray
    quality: np.ndarray
    top_z: np.ndarray
    clear: np.ndarray


def object_grasp_candidates(
    mesh: trimesh.Trimesh, rng: np.random.Generator, config: LabelConfig = LabelConfig()
) -> ObjectGraspCandidates:
    """Antipodal grasps of ``mesh`` (object frame) with their top heights and finger
    clearance, then its plate grasps (always clear: the model checks the fingers' landing)."""
    grasps = sample_antipodal_grasps(
        mesh,
        rng,
        n_samples=config.n_samples,
        max_width_m=config.max_width_m,
        friction_coef=config.friction_coef,
    )
    centre, axis = grasps.centre, grasps.axis
    horizontal = axis.copy()
    horizontal[:, 2] = 0.0
    horizontal /= np.maximum(np.linalg.norm(horizontal, axis=1, keepdims=True), 1e-9)
    plate = np.cross([0.0, 0.0, 1.0], horizontal)

    # The top of what the fingers straddle: the highest surface over the footprint between
    # the contacts (5 points along the jaw, 3 across the plate), e.g. a glass's rim.
    footprint = [
        grasps.contact_a + (grasps.contact_b - grasps.contact_a) * along + plate * across
        for along in np.linspace(0.0, 1.0, 5)
        for across in (-0.5 * config.plate_m, 0.0, 0.5 * config.plate_m)
    ]
    footprint_xy = np.concatenate([p[:, :2] for p in footprint])
    top_z = highest_surface_z(mesh, footprint_xy).reshape(len(footprint), -1).max(axis=0)

    # Beside each contact, over the whole footprint of the open finger (from the contact out to
    # ``finger_clearance_m``, one plate wide): the finger's column must stay clear of the
    # object down to the contacts' height.
    probes = []
    for contact, sign in ((grasps.contact_a, -1.0), (grasps.contact_b, 1.0)):
        for out in np.linspace(0.002, config.finger_clearance_m, 6):
            for across in np.linspace(-0.5, 0.5, 5) * config.plate_m:
                probes.append(contact + sign * horizontal * out + plate * across)
    probe_xy = np.concatenate([p[:, :2] for p in probes])
    probe_top = highest_surface_z(mesh, probe_xy).reshape(len(probes), -1)
    clear = np.all(probe_top < centre[None, :, 2], axis=0)
    plates = sample_plate_grasps(
        mesh,
        rng,
        config.n_plate_lines,
        PlateGeometry(
            max_width_m=config.max_width_m,
            plate_m=config.plate_m,
            finger_reach_m=config.finger_reach_m,
            finger_clearance_m=config.finger_clearance_m,
            min_centre_height_m=config.min_centre_height_m,
            friction_coef=config.friction_coef,
        ),
    )
    return ObjectGraspCandidates(
        centre=np.concatenate([centre, plates.centre]),
        axis=np.concatenate([axis, plates.axis]),
        width_m=np.concatenate([grasps.width_m, plates.width_m]),
        quality=np.concatenate([grasps.quality, plates.quality]),
        top_z=np.concatenate([top_z - centre[:, 2], plates.top_z]),
        clear=np.concatenate([clear, np.ones(len(plates), dtype=bool)]),
    )


@dataclass(frozen=True)
class ViewGrasps:
    """The ground-truth grasps of one view, in the image and in the world.

    Row ``i`` of every array describes the same grasp: the rectangle is the grasp seen from
    the camera, the world quantities are what a top-down grasp of it executes.

    Attributes:
        rects: ``(M, 5)`` rectangles ``(x, y, w, h, theta)`` [px, deg].
        scores: ``(M,)`` in ``(0.5, 1]``.
        top_m: ``(M, 3)`` the object's top surface above the contacts' centre (the
            rectangle's centre point), world frame [m].
        jaw_axis: ``(M, 3)`` unit horizontal jaw axis, world frame.
        width_m: ``(M,)`` distance between the two contacts [m].
    """

    rects: np.ndarray
    scores: np.ndarray
    top_m: np.ndarray
    jaw_axis: np.ndarray
    width_m: np.ndarray

    @classmethod
    def empty(cls) -> ViewGrasps:
        return cls(np.zeros((0, 5)), np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0))

    @classmethod
    def concatenate(cls, parts: Sequence[ViewGrasps]) -> ViewGrasps:
        """The grasps of ``parts`` (e.g. each object of a clutter scene), in their order."""
        if not parts:
            return cls.empty()
        return cls(
            *(
                np.concatenate([getattr(part, f.name) for part in parts])
                for f in dataclasses.fields(cls)
            )
        )

    def __len__(self) -> int:
        return len(self.rects)


def ground_truth_rectangles(
    candidates: ObjectGraspCandidates,
    T_world_object: np.ndarray,
    table_z_m: float,
    frame: CameraFrame,
    config: LabelConfig = LabelConfig(),
) -> tuple[np.ndarray, np.ndarray]:
    """Ground-truth rectangles ``(M, 5)`` and scores ``(M,)`` in ``(0.5, 1]`` for one view.

    Uses the *true* camera pose of ``frame`` and its (exact) depth for visibility. The score
    grows with antipodal quality and with closeness to the object's centre.
    """
    grasps = ground_truth_grasps(candidates, T_world_object, table_z_m, frame, config)
    return grasps.rects, grasps.scores


def ground_truth_grasps(
    candidates: ObjectGraspCandidates,
    T_world_object: np.ndarray,
    table_z_m: float,
    frame: CameraFrame,
    config: LabelConfig = LabelConfig(),
) -> ViewGrasps:
    """The grasps behind :func:`ground_truth_rectangles`: its rectangles and scores with
    the 3D grasp of each (top point, jaw axis, width in the world frame)."""
    R, t = T_world_object[:3, :3], T_world_object[:3, 3]
    centre = candidates.centre @ R.T + t
    axis = candidates.axis @ R.T
    top = (candidates.centre + np.outer(candidates.top_z, [0.0, 0.0, 1.0])) @ R.T + t
    keep = (
        candidates.clear
        & (np.abs(axis[:, 2]) < np.sin(np.deg2rad(config.max_jaw_tilt_deg)))
        & (centre[:, 2] - table_z_m > config.min_centre_height_m)
        & (top[:, 2] - centre[:, 2] < config.finger_reach_m)
    )
    if not keep.any():
        return ViewGrasps.empty()
    centre, axis, top = centre[keep], axis[keep], top[keep]
    width = candidates.width_m[keep]
    quality = candidates.quality[keep]

    T_camera_world = np.linalg.inv(frame.T_world_camera)
    to_camera = lambda p: p @ T_camera_world[:3, :3].T + T_camera_world[:3, 3]  # noqa: E731
    top_camera = to_camera(top)
    pixels = frame.intrinsics.project(top_camera)
    height, width_px = frame.depth_m.shape
    cols, rows = np.round(pixels[:, 0]).astype(int), np.round(pixels[:, 1]).astype(int)
    inside = (cols >= 0) & (cols < width_px) & (rows >= 0) & (rows < height)
    seen = np.full(len(top), np.nan)
    seen[inside] = frame.depth_m[rows[inside], cols[inside]]
    # Nothing hides the top point (on a hollow object it may lie in the air over the cavity).
    visible = seen > top_camera[:, 2] - config.visible_tolerance_m
    if not visible.any():
        return ViewGrasps.empty()

    top, axis, width, quality = top[visible], axis[visible], width[visible], quality[visible]
    jaw = axis.copy()
    jaw[:, 2] = 0.0
    jaw /= np.linalg.norm(jaw, axis=1, keepdims=True)
    plate = np.cross([0.0, 0.0, 1.0], jaw)
    corners = grasp_corners_3d(top, jaw, plate, width, config.plate_m)  # (M, 4, 3)
    corner_px = frame.intrinsics.project(to_camera(corners.reshape(-1, 3))).reshape(-1, 4, 2)
    rects = rectangles_from_corners(corner_px)

    object_xy = t[:2]
    spread = np.linalg.norm(top[:, :2] - object_xy, axis=1)
    centrality = 1.0 / (1.0 + spread / 0.02)
    scores = 0.5 + 0.5 * (0.5 * np.clip(quality, 0.0, 1.0) + 0.5 * centrality)
    return ViewGrasps(rects, scores, top, jaw, width)


def chord_rectangles(
    mask: np.ndarray,
    rng: np.random.Generator,
    count: int,
    plate_px: float,
    min_chord_px: int = 3,
) -> np.ndarray:
    """``(K <= count, 5)`` rectangles across the object's silhouette ``mask (H, W)``: each
    through a pixel of the mask drawn with ``rng``, at an angle drawn uniformly, spanning
    the mask's chord along that angle through the pixel (its two ends where the line leaves
    the mask), ``plate_px`` tall, centred on the chord. They know nothing of the surface:
    candidates for verification by physics, where the antipodal labels find nothing.
    """
    rows, cols = np.nonzero(mask)
    if len(rows) == 0 or count < 1:
        return np.zeros((0, 5))
    height, width = mask.shape
    steps = np.arange(-max(height, width), max(height, width) + 1, dtype=np.float64)
    rects = []
    for _ in range(count):
        pick = int(rng.integers(len(rows)))
        theta_deg = float(rng.uniform(-90.0, 90.0))
        direction = jaw_axis(theta_deg)
        xs = np.round(cols[pick] + steps * direction[0]).astype(int)
        ys = np.round(rows[pick] + steps * direction[1]).astype(int)
        inside = (xs >= 0) & (xs < width) & (ys >= 0) & (ys < height)
        on = np.zeros(len(steps), dtype=bool)
        on[inside] = mask[ys[inside], xs[inside]]
        centre = len(steps) // 2  # the drawn pixel, on the mask
        left = centre - int(np.argmin(on[centre::-1])) + 1 if not on[0] else 0
        right = centre + int(np.argmin(on[centre:])) - 1 if not on[-1] else len(steps) - 1
        chord_px = float(steps[right] - steps[left] + 1.0)  # pixel centres: one pixel more
        if chord_px < min_chord_px:
            continue
        middle = 0.5 * (steps[left] + steps[right])
        x, y = cols[pick] + middle * direction[0], rows[pick] + middle * direction[1]
        rects.append([x, y, chord_px, plate_px, theta_deg])
    return np.array(rects, dtype=np.float64).reshape(-1, 5)
