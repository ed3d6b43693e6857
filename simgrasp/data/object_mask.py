"""Which pixels of a tabletop depth image show objects: those in front of the table plane.

For a pinhole camera, the inverse depth of a plane is affine in the pixel coordinates:
``1 / z(u, v) = a u + b v + c`` (image pixels ``u`` right, ``v`` down; ``z`` along the optical
axis [m]). The table is fitted so by least squares on all valid pixels, then refitted on the
pixels not in front of the last fit (objects lie in front of the table, holes are NaN or
<= 0), a few times; a pixel more than ``clearance_m`` in front of the plane is an object. No
camera intrinsics or table pose are needed, so it applies to any Cornell-layout image whose
background is a table filling most of the view.
"""

from __future__ import annotations

import numpy as np

#: Depth [m] in front of the table plane from which a pixel counts as an object.
OBJECT_CLEARANCE_M = 0.01

#: Refits of the plane on the pixels not in front of the previous fit.
PLANE_REFITS = 4


def table_inverse_depth(depth_m: np.ndarray, clearance_m: float = OBJECT_CLEARANCE_M) -> np.ndarray:
    """``(3,)`` coefficients ``(a, b, c)`` of the table's inverse depth ``a u + b v + c``
    [1/m] fitted to ``depth_m (H, W)`` [m] (see the module docstring); ValueError when fewer
    than 3 pixels are valid."""
    h, w = depth_m.shape
    v, u = np.mgrid[0:h, 0:w]
    valid = np.isfinite(depth_m) & (depth_m > 0)
    if valid.sum() < 3:
        raise ValueError("a depth image needs at least 3 valid pixels to fit the table")
    design = np.column_stack([u[valid], v[valid], np.ones(int(valid.sum()))]).astype(np.float64)
    depth = depth_m[valid].astype(np.float64)
    on_table = np.ones(len(depth), dtype=bool)
    for _ in range(PLANE_REFITS):
        coefficients = np.linalg.lstsq(design[on_table], 1.0 / depth[on_table], rcond=None)[0]
        table_depth = 1.0 / (design @ coefficients)
        on_table = depth > table_depth - clearance_m
        if on_table.sum() < 3:
            break
    return coefficients


def object_mask(depth_m: np.ndarray, clearance_m: float = OBJECT_CLEARANCE_M) -> np.ndarray:
    """``(H, W) bool``: the pixels of ``depth_m (H, W)`` [m] more than ``clearance_m`` in front
    of the fitted table plane (holes are never objects)."""
    a, b, c = table_inverse_depth(depth_m, clearance_m)
    h, w = depth_m.shape
    v, u = np.mgrid[0:h, 0:w]
    table_depth = 1.0 / (a * u + b * v + c)
    with np.errstate(invalid="ignore"):
        return np.isfinite(depth_m) & (depth_m > 0) & (depth_m < table_depth - clearance_m)
