"""Top-down grasps of the parallel-plate gripper, found by closing its plates across the
object's height profile (geometry only, no physics).

The antipodal sampler (:mod:`simgrasp.groundtruth.antipodal`) pairs surface points whose normals
face each other; flat plates need no such pair. Coming down from above and closing, each
plate stops at the outermost object material it meets, whatever the surface normal there
(a bar squeezed at a slant, a disc's rim, both handles of pliers at once). This module
models that motion on the object's *height map* (the highest surface above each point of
the table plane), in the object's rest frame (z up, the object resting on its lowest point):

1. a *closing line* is drawn: a point of the object's footprint and a jaw direction in the
   table plane; along it the height profile ``h(u)`` [m] is the highest surface within the
   plate's width (``plate_m`` across the line) at jaw coordinate ``u`` [m];
2. for each run of the profile above the table floor (and each span of runs with gaps
   between, up to ``max_width_m``), the jaws straddle it: the grasp's top is the highest
   surface between the ends, the fingertips go down ``finger_reach_m`` below it but stay
   ``min_centre_height_m`` above the table, and the plates close on the outermost material
   at or above the fingertips (repeated until the ends and the top agree);
3. the grasp is kept when the open fingers come down clear of the object (no material at
   or above the fingertips within ``finger_clearance_m`` beyond each contact), the width
   lies within ``[MIN_WIDTH_M, max_width_m]``, and each plate bears on material over at
   least ``MIN_BEARING`` of its width (a plate's edge grazing a corner holds nothing), and
   the two contacts lie close enough across the plates for friction to hold the couple
   their squeeze makes: lateral offset ``<= friction_coef * width`` (a box's corner pinched
   diagonally twists out), and the object's width between the fingers is a local minimum
   over the jaw angle within ``SQUEEZE_SLACK_M`` (turned ``SQUEEZE_TURN_RAD`` either way,
   it is not narrower): otherwise the squeeze turns the object round, dragging it.

A grasp's quality is the share of the plate's width that bears on material within
``CONTACT_DEPTH_M`` of each contact (the worse of the two): a plate pressed on a flat face
scores 1, on a 3 cm bar crossed square about 0.8, on a corner or a thin edge crossed at a
slant 1 / ``ACROSS_SAMPLES``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

#: Samples of the height profile across the plate's width.
ACROSS_SAMPLES = 9
#: Grid step of the height map and of the profile along the jaw [m].
PROFILE_STEP_M = 0.001
#: How deep inside a contact material still bears on the plate, for the quality [m].
CONTACT_DEPTH_M = 0.002
#: The jaw turn [rad] over which a grasp must be the object's narrowest width ...
SQUEEZE_TURN_RAD = float(np.deg2rad(10.0))
#: ... within this much [m]: half of it is how far each contact slides as the object turns,
#: well inside the 1 cm the trial allows the object to be dragged.
SQUEEZE_SLACK_M = 0.003
#: Least share of a plate's width that must bear on material at each contact.
MIN_BEARING = 2.0 / ACROSS_SAMPLES
#: Narrowest grasp kept [m].
MIN_WIDTH_M = 0.002
#: Times the jaws' ends and the grasp's top are re-derived before a grasp is dropped.
_SETTLE_ITERATIONS = 3


@dataclass(frozen=True)
class HeightMap:
    """The highest surface of a mesh above a regular grid of the xy plane.

    Attributes:
        origin_xy_m: ``(2,)`` xy of cell ``[0, 0]``'s centre [m].
        step_m: cell size [m].
        heights_m: ``(ny, nx)`` highest surface z [m] above each cell centre; ``-inf`` where
            the mesh has none (and everywhere outside the grid).
    """

    origin_xy_m: np.ndarray
    step_m: float
    heights_m: np.ndarray

    def at(self, xy_m: np.ndarray) -> np.ndarray:
        """Heights [m] at points ``xy_m (..., 2)`` (nearest cell), ``-inf`` off the grid."""
        cells = np.rint((np.asarray(xy_m) - self.origin_xy_m) / self.step_m).astype(np.int64)
        ny, nx = self.heights_m.shape
        inside = (cells[..., 0] >= 0) & (cells[..., 0] < nx) & (cells[..., 1] >= 0)
        inside &= cells[..., 1] < ny
        out = np.full(cells.shape[:-1], -np.inf)
        out[inside] = self.heights_m[cells[..., 1][inside], cells[..., 0][inside]]
        return out

    def footprint_xy_m(self) -> np.ndarray:
        """``(N, 2)`` centres [m] of the cells under the mesh."""
        rows, cols = np.nonzero(np.isfinite(self.heights_m))
        return self.origin_xy_m + self.step_m * np.column_stack([cols, rows])


def highest_surface_z(mesh: trimesh.Trimesh, xy: np.ndarray) -> np.ndarray:
    """``(N,)`` z [m] of the highest mesh surface above each ``xy (N, 2)``; -inf where none."""
    top = np.full(len(xy), -np.inf)
    if len(xy) == 0:
        return top
    start_z = float(mesh.bounds[1, 2]) + 0.05
    origins = np.column_stack([xy, np.full(len(xy), start_z)])
    directions = np.tile([0.0, 0.0, -1.0], (len(xy), 1))
    locations, ray_ids, _ = mesh.ray.intersects_location(origins, directions, multiple_hits=False)
    if len(ray_ids) == 0:  # trimesh returns a 1-D empty array when no ray hits
        return top
    np.maximum.at(top, ray_ids, np.reshape(locations, (-1, 3))[:, 2])
    return top


def height_map(mesh: trimesh.Trimesh, step_m: float = PROFILE_STEP_M) -> HeightMap:
    """The :class:`HeightMap` of ``mesh`` on a ``step_m`` grid over its xy bounds
    (:func:`highest_surface_z` at every cell centre)."""
    low, high = np.asarray(mesh.bounds[0, :2]), np.asarray(mesh.bounds[1, :2])
    nx, ny = (np.floor((high - low) / step_m).astype(int) + 1).tolist()
    xs = low[0] + step_m * np.arange(nx)
    ys = low[1] + step_m * np.arange(ny)
    grid = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    heights = highest_surface_z(mesh, grid)
    return HeightMap(low.astype(np.float64), float(step_m), heights.reshape(ny, nx))


@dataclass(frozen=True)
class PlateGrasps:
    """K top-down plate grasps in the mesh's rest frame [m].

    Attributes:
        centre: ``(K, 3)`` midpoint between the contacts, at the middle of the height the
            plates squeeze (between the fingertips and the grasp's top).
        axis: ``(K, 3)`` unit horizontal jaw axis (contact a -> contact b).
        width_m: ``(K,)`` distance between the contacts [m].
        quality: ``(K,)`` in ``(0, 1]``: share of the plate's width touching at the worse contact.
        top_z: ``(K,)`` height of the highest surface between the contacts above ``centre`` [m].
    """

    centre: np.ndarray
    axis: np.ndarray
    width_m: np.ndarray
    quality: np.ndarray
    top_z: np.ndarray

    def __len__(self) -> int:
        return len(self.width_m)


@dataclass(frozen=True)
class PlateGeometry:
    """The gripper as the closing model sees it (all [m]); see the module docstring."""

    max_width_m: float
    plate_m: float
    finger_reach_m: float
    finger_clearance_m: float
    min_centre_height_m: float
    friction_coef: float


def sample_plate_grasps(
    mesh: trimesh.Trimesh, rng: np.random.Generator, n_lines: int, geometry: PlateGeometry
) -> PlateGrasps:
    """Plate grasps of ``mesh`` (rest frame) along ``n_lines`` closing lines, each through a
    footprint point drawn uniformly with ``rng`` at a jaw angle drawn uniformly in
    ``[0, pi)``; a line may give several grasps (one per span of profile runs)."""
    heights = height_map(mesh)
    footprint = heights.footprint_xy_m()
    if len(footprint) == 0 or n_lines < 1:
        return _empty()
    floor = float(mesh.bounds[0, 2]) + geometry.min_centre_height_m
    points = footprint[rng.integers(len(footprint), size=n_lines)]
    points = points + rng.uniform(-0.5, 0.5, size=points.shape) * heights.step_m
    angles = rng.uniform(0.0, np.pi, size=n_lines)
    jaw = np.column_stack([np.cos(angles), np.sin(angles)])
    # From the line's point a grasp may span the jaws' whole width either way, and the
    # fingers land beyond it.
    reach = geometry.max_width_m + geometry.finger_clearance_m + 2.0 * PROFILE_STEP_M
    half_samples = np.ceil(reach / PROFILE_STEP_M)
    u = PROFILE_STEP_M * np.arange(-half_samples, half_samples + 1)  # (U,) jaw coordinate [m]
    v = 0.5 * geometry.plate_m * np.linspace(-1.0, 1.0, ACROSS_SAMPLES)
    profiles = heights.at(_band_samples(points, angles, u, v))  # (L, U, V)
    found = [
        (line, grasp)
        for line in range(n_lines)
        for grasp in _line_grasps(profiles[line], floor, geometry)
    ]
    if not found:
        return _empty()
    lines = np.array([line for line, _ in found])
    columns = zip(*(grasp for _, grasp in found), strict=True)
    a, b, top, fingertip, quality = (np.array(column) for column in columns)
    middle_u = 0.5 * (u[a] + u[b])
    centre_z = 0.5 * (fingertip + top)
    centre = np.column_stack([points[lines] + middle_u[:, None] * jaw[lines], centre_z])
    axis = np.column_stack([jaw[lines], np.zeros(len(lines))])
    width = (b - a) * PROFILE_STEP_M  # contact to contact [m]
    slack = _squeeze_slack_m(
        heights, centre[:, :2], angles[lines], width, fingertip, u, v, geometry
    )
    keep = slack <= SQUEEZE_SLACK_M
    return PlateGrasps(centre[keep], axis[keep], width[keep], quality[keep], (top - centre_z)[keep])


def _band_samples(
    points: np.ndarray, angles: np.ndarray, u: np.ndarray, v: np.ndarray
) -> np.ndarray:
    """``(L, U, V, 2)`` xy [m] of the plate's band along each line: through ``points (L, 2)``
    at jaw angles ``angles (L,)`` [rad], at jaw coordinates ``u (U,)`` and across ``v (V,)``."""
    jaw = np.column_stack([np.cos(angles), np.sin(angles)])
    across = np.column_stack([-jaw[:, 1], jaw[:, 0]])
    return (
        points[:, None, None, :]
        + u[None, :, None, None] * jaw[:, None, None, :]
        + v[None, None, :, None] * across[:, None, None, :]
    )


def _squeeze_slack_m(
    heights: HeightMap,
    centre_xy: np.ndarray,
    angles: np.ndarray,
    width_m: np.ndarray,
    fingertip_m: np.ndarray,
    u: np.ndarray,
    v: np.ndarray,
    geometry: PlateGeometry,
) -> np.ndarray:
    """``(G,)`` how much narrower [m] the material between the open fingers is with the jaw
    turned ``SQUEEZE_TURN_RAD`` either way about each grasp's centre: a squeeze turns the
    object towards its narrower width (a parallel-jaw squeeze settles in a local minimum of
    the object's width over the jaw angle), so a grasp with slack drags the object round."""
    window = 0.5 * width_m + geometry.finger_clearance_m  # (G,) the open fingers' reach
    narrowest = np.full(len(width_m), np.inf)
    for turn in (-SQUEEZE_TURN_RAD, SQUEEZE_TURN_RAD):
        profile = heights.at(_band_samples(centre_xy, angles + turn, u, v)).max(axis=2)  # (G, U)
        touched = (profile >= fingertip_m[:, None]) & (np.abs(u)[None, :] <= window[:, None])
        any_touched = touched.any(axis=1)
        low = np.where(touched, u[None, :], np.inf).min(axis=1)
        high = np.where(touched, u[None, :], -np.inf).max(axis=1)
        narrowest = np.minimum(narrowest, np.where(any_touched, high - low, np.inf))
    return width_m - narrowest


def _empty() -> PlateGrasps:
    return PlateGrasps(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0), np.zeros(0), np.zeros(0))


def _runs(occupied: np.ndarray) -> list[tuple[int, int]]:
    """``[(first, last), ...]`` index ranges of the True runs of ``occupied (U,)``."""
    edges = np.diff(np.concatenate([[0], occupied.astype(np.int8), [0]]))
    starts, stops = np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0] - 1
    return list(zip(starts.tolist(), stops.tolist(), strict=True))


def _line_grasps(
    profile: np.ndarray, floor_m: float, geometry: PlateGeometry
) -> list[tuple[int, int, float, float, float]]:
    """Grasps ``(a, b, top_m, fingertip_m, quality)`` along one line: contact indices into
    the profile ``(U, V)`` [m] (per jaw coordinate, per sample across the plate), the grasp's
    top and the fingertips' height [m], and the contact quality."""
    height = profile.max(axis=1)  # (U,)
    centre = len(height) // 2
    runs = _runs(height >= floor_m)
    on_line = [i for i, (first, last) in enumerate(runs) if first <= centre <= last]
    if not on_line:
        return []
    step = PROFILE_STEP_M
    max_span = int(np.floor(geometry.max_width_m / step)) - 1
    clear = int(np.ceil(geometry.finger_clearance_m / step))
    grasps = []
    # Every span of runs that contains the line's point: the run itself, and it with its
    # neighbours on either side as long as the whole fits between the jaws.
    for i in range(on_line[0], -1, -1):
        for j in range(on_line[0], len(runs)):
            a, b = runs[i][0], runs[j][1]
            if b - a > max_span:
                break
            settled = _settle(height, profile, a, b, floor_m, geometry.finger_reach_m, clear)
            if settled is None:
                continue
            grasp, offset = settled
            width = (grasp[1] - grasp[0]) * step
            if (
                grasp[4] >= MIN_BEARING - 1e-9
                and width >= MIN_WIDTH_M
                and offset * 0.5 * geometry.plate_m <= geometry.friction_coef * width
            ):
                grasps.append(grasp)
        if runs[on_line[0]][1] - runs[i][0] > max_span:
            break
    return grasps


def _settle(
    height: np.ndarray,
    profile: np.ndarray,
    a: int,
    b: int,
    floor_m: float,
    reach_m: float,
    clear: int,
) -> tuple[tuple[int, int, float, float, float], float] | None:
    """The plates' contacts on the span ``[a, b]`` of the height profile, and their lateral
    offset (in half plate widths), or None.

    The top is the highest surface in the span; the fingertips go ``reach_m`` below it (not
    below ``floor_m``); the contacts are the outermost samples at or above the fingertips;
    the span is re-derived from them until it no longer changes. The grasp is dropped when
    it does not settle, or when material at or above the fingertips lies within ``clear``
    samples beyond a contact (the finger would land on it)."""
    for _ in range(_SETTLE_ITERATIONS):
        top = float(height[a : b + 1].max())
        fingertip = max(top - reach_m, floor_m)
        touching = np.nonzero(height[a : b + 1] >= fingertip)[0]
        new_a, new_b = a + int(touching[0]), a + int(touching[-1])
        if (new_a, new_b) == (a, b):
            break
        a, b = new_a, new_b
    else:
        return None
    outside = np.concatenate([height[max(a - clear, 0) : a], height[b + 1 : b + 1 + clear]])
    if a - clear < 0 or b + clear >= len(height) or np.any(outside >= fingertip):
        return None
    depth = int(round(CONTACT_DEPTH_M / PROFILE_STEP_M))
    bearing = profile >= fingertip  # (U, V)
    across = np.linspace(-1.0, 1.0, profile.shape[1])  # in half plate widths
    at_a = bearing[a : a + depth + 1].any(axis=0)
    at_b = bearing[max(b - depth, 0) : b + 1].any(axis=0)
    quality = min(float(np.mean(at_a)), float(np.mean(at_b)))
    offset = abs(float(across[at_a].mean()) - float(across[at_b].mean()))
    return (a, b, top, fingertip, quality), offset
