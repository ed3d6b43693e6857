"""Reading and writing datasets in the Cornell grasping layout.

One sample ``pcdXXXX`` (XXXX: the image number, 4 digits or more) is, in any sub-folder of
the dataset root (Cornell ships folders ``01`` .. ``10``):

- ``pcdXXXXr.png``: the colour image.
- ``pcdXXXXd.tiff``: depth, float32 metres, NaN where the sensor returned nothing; or, if
  absent, ``pcdXXXX.txt``: the PCD point cloud (ASCII, fields ``x y z rgb index``, ``index``
  = row * width + col), turned into depth as the point's distance from the camera
  ``sqrt(x^2 + y^2 + z^2)`` times ``pcd_unit_m`` (Cornell's clouds are in millimetres);
  pixels without a point are NaN.
- ``pcdXXXXcpos.txt`` / ``pcdXXXXcneg.txt``: graspable / not graspable rectangles, 4 lines
  ``x y`` per rectangle (corners p0..p3, see :mod:`simgrasp.grasp.rectangle`); rectangles with a NaN
  coordinate are skipped.
- ``z.txt`` anywhere under the root (Cornell: ``processedData/z.txt``): the image -> object
  mapping, one line per image ``<image number> <object id> [description ...]``.

The simulator writes its datasets with :func:`write_sample`, so one reader serves both.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from simgrasp.errors import UserError
from simgrasp.grasp.rectangle import rectangle_corners, rectangles_from_corners

#: The image -> object mapping file.
MAPPING_FILE = "z.txt"
#: Unit of Cornell's PCD coordinates [m].
CORNELL_PCD_UNIT_M = 0.001

_RGB_NAME = re.compile(r"^pcd(\d{4,})r\.png$")


@dataclass(frozen=True)
class CornellSample:
    """One image of a Cornell-layout dataset.

    Attributes:
        image_id: the image number (the ``XXXX`` of ``pcdXXXX``).
        rgb: ``(H, W, 3) uint8``, R, G, B.
        depth_m: ``(H, W) float32`` [m], NaN where unknown.
        grasps: ``(N, 5)`` graspable rectangles (pixels, degrees).
        negative_grasps: ``(M, 5)`` rectangles labelled not graspable.
        object_id: the object shown, from the mapping file ("" when there is none).
    """

    image_id: int
    rgb: np.ndarray
    depth_m: np.ndarray
    grasps: np.ndarray
    negative_grasps: np.ndarray
    object_id: str


def sample_stem(image_id: int) -> str:
    """``pcdXXXX``: the file name prefix of image ``image_id``."""
    return f"pcd{image_id:04d}"


def read_rectangles(path: Path) -> np.ndarray:
    """Rectangles ``(N, 5)`` from a ``cpos``/``cneg`` file; missing file -> ``(0, 5)``."""
    path = Path(path)
    if not path.is_file():
        return np.zeros((0, 5))
    rows = [line.split() for line in path.read_text().splitlines() if line.strip()]
    if len(rows) % 4 or any(len(row) != 2 for row in rows):
        raise UserError(f"{path}: expected 4 lines 'x y' per rectangle, got {len(rows)} lines")
    try:
        corners = np.array(rows, dtype=np.float64).reshape(-1, 4, 2)
    except ValueError as error:
        raise UserError(f"{path}: not a list of numbers ({error})") from error
    corners = corners[np.all(np.isfinite(corners), axis=(1, 2))]
    return rectangles_from_corners(corners) if len(corners) else np.zeros((0, 5))


def write_rectangles(path: Path, rects: np.ndarray) -> None:
    """Write rectangles ``(N, 5)`` as Cornell corner lines (inverse of :func:`read_rectangles`)."""
    Path(path).write_text(corner_lines(rects))


def corner_lines(rects: np.ndarray) -> str:
    """Rectangles ``(N, 5)`` as the text of a ``cpos``/``cneg`` file: 4 lines ``x y`` each."""
    corners = rectangle_corners(np.asarray(rects, dtype=np.float64).reshape(-1, 5))
    return "".join(f"{x:.6f} {y:.6f}\n" for x, y in corners.reshape(-1, 2))


def read_pcd_depth(path: Path, image_hw: tuple[int, int], unit_m: float) -> np.ndarray:
    """Depth ``(H, W) float32`` [m] from an ASCII PCD file (see the module docstring)."""
    lines = Path(path).read_text().splitlines()
    data_line = next((i for i, line in enumerate(lines) if line.split()[:1] == ["DATA"]), None)
    if data_line is None:
        raise UserError(f"{path}: no PCD header (FIELDS ... / DATA ascii) found")
    header = {words[0]: words[1:] for words in map(str.split, lines[: data_line + 1]) if words}
    fields = header.get("FIELDS", [])
    if header["DATA"] != ["ascii"] or not {"x", "y", "z", "index"} <= set(fields):
        raise UserError(f"{path}: need an ascii PCD with fields x y z index")
    values = np.fromstring("\n".join(lines[data_line + 1 :]), sep=" ")  # C parser: fast
    if values.size % len(fields):
        raise UserError(f"{path}: PCD rows do not all have the {len(fields)} fields {fields}")
    points = values.reshape(-1, len(fields))
    xyz = points[:, [fields.index("x"), fields.index("y"), fields.index("z")]]
    index = points[:, fields.index("index")].astype(np.int64)
    depth = np.full(image_hw[0] * image_hw[1], np.nan, dtype=np.float32)
    inside = (index >= 0) & (index < depth.size)
    depth[index[inside]] = np.linalg.norm(xyz[inside], axis=1) * unit_m
    return depth.reshape(image_hw)


def read_object_mapping(root: Path) -> dict[int, str]:
    """Image number -> object id from the first ``z.txt`` under ``root`` ({} if none)."""
    found = sorted(Path(root).rglob(MAPPING_FILE))
    mapping: dict[int, str] = {}
    if not found:
        return mapping
    for number, line in enumerate(found[0].read_text().splitlines(), start=1):
        words = line.split()
        if not words:
            continue
        if len(words) < 2 or not words[0].isdigit():
            raise UserError(f"{found[0]}:{number}: expected '<image number> <object id> ...'")
        mapping[int(words[0])] = words[1]
    return mapping


class CornellDataset:
    """The samples of a Cornell-layout folder, read lazily, ordered by image number.

    Args:
        root: the dataset folder (searched recursively).
        pcd_unit_m: unit of PCD coordinates, used only where no ``d.tiff`` exists.
    """

    def __init__(self, root: Path | str, pcd_unit_m: float = CORNELL_PCD_UNIT_M) -> None:
        self.root = Path(root)
        if not self.root.is_dir():
            raise UserError(f"dataset folder {self.root} does not exist")
        found = {}
        for path in self.root.rglob("pcd*r.png"):
            match = _RGB_NAME.match(path.name)
            if match:
                found[int(match.group(1))] = path.parent
        if not found:
            raise UserError(
                f"no Cornell images (pcdXXXXr.png) under {self.root}; "
                "point --data at a folder in the Cornell layout"
            )
        self.image_ids: tuple[int, ...] = tuple(sorted(found))
        self._folders = found
        mapping = read_object_mapping(self.root)
        self.object_ids: tuple[str, ...] = tuple(mapping.get(i, "") for i in self.image_ids)
        self.pcd_unit_m = pcd_unit_m

    def __len__(self) -> int:
        return len(self.image_ids)

    def _path(self, image_id: int, suffix: str) -> Path:
        return self._folders[image_id] / f"{sample_stem(image_id)}{suffix}"

    def grasps(self, index: int) -> np.ndarray:
        """``(N, 5)`` graspable rectangles of sample ``index`` (without reading images)."""
        return read_rectangles(self._path(self.image_ids[index], "cpos.txt"))

    def __getitem__(self, index: int) -> CornellSample:
        image_id = self.image_ids[index]
        bgr = cv2.imread(str(self._path(image_id, "r.png")), cv2.IMREAD_COLOR)
        if bgr is None:
            raise UserError(f"cannot read image {self._path(image_id, 'r.png')}")
        rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
        return CornellSample(
            image_id=image_id,
            rgb=rgb,
            depth_m=self._depth(image_id, rgb.shape[:2]),
            grasps=self.grasps(index),
            negative_grasps=read_rectangles(self._path(image_id, "cneg.txt")),
            object_id=self.object_ids[index],
        )

    def _depth(self, image_id: int, image_hw: tuple[int, int]) -> np.ndarray:
        tiff, pcd = self._path(image_id, "d.tiff"), self._path(image_id, ".txt")
        if tiff.is_file():
            depth = cv2.imread(str(tiff), cv2.IMREAD_UNCHANGED)
            if depth is None or depth.shape != image_hw:
                raise UserError(f"{tiff}: expected a float32 depth image of size {image_hw}")
            return depth.astype(np.float32)
        if pcd.is_file():
            return read_pcd_depth(pcd, image_hw, self.pcd_unit_m)
        raise UserError(f"{sample_stem(image_id)} has no depth: neither {tiff.name} nor {pcd.name}")


def write_sample(
    root: Path | str,
    image_id: int,
    rgb: np.ndarray,
    depth_m: np.ndarray,
    grasps: np.ndarray,
    negative_grasps: np.ndarray | None = None,
    object_id: str = "0",
    description: str = "",
) -> Path:
    """Write one sample in the Cornell layout under ``root`` and register it in ``z.txt``.

    Args:
        image_id: the image number; its files are ``pcd{image_id:04d}*``.
        rgb: ``(H, W, 3) uint8`` R, G, B.
        depth_m: ``(H, W)`` [m], NaN for holes; stored as float32 ``d.tiff``.
        grasps, negative_grasps: ``(N, 5)`` rectangles.
        object_id: one word naming the object (object-wise splits keep its images together).
        description: free text after the object id in ``z.txt``.

    Returns:
        the colour image's path.
    """
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    if not object_id or len(object_id.split()) != 1:
        raise ValueError(f"object_id must be one non-empty word, got {object_id!r}")
    stem = root / sample_stem(image_id)
    rgb_path = stem.with_name(stem.name + "r.png")
    cv2.imwrite(str(rgb_path), cv2.cvtColor(np.asarray(rgb, dtype=np.uint8), cv2.COLOR_RGB2BGR))
    cv2.imwrite(str(stem.with_name(stem.name + "d.tiff")), np.asarray(depth_m, dtype=np.float32))
    write_rectangles(stem.with_name(stem.name + "cpos.txt"), grasps)
    negatives = np.zeros((0, 5)) if negative_grasps is None else negative_grasps
    write_rectangles(stem.with_name(stem.name + "cneg.txt"), negatives)
    with (root / MAPPING_FILE).open("a") as mapping:
        mapping.write(f"{image_id:04d} {object_id} {description}".rstrip() + "\n")
    return rgb_path
