"""The Cornell-layout reader and writer on generated fixtures."""

import numpy as np
import pytest

from simgrasp.data import (
    CornellDataset,
    read_pcd_depth,
    read_rectangles,
    write_rectangles,
    write_sample,
)
from simgrasp.errors import UserError
from simgrasp.grasp.rectangle import angle_difference_deg

REFERENCE_LINES = "253 319.7\n309 324\n307 350\n251 345.7\n"


def _sample(rng, h=48, w=64):
    rgb = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
    depth = rng.uniform(0.5, 0.9, (h, w)).astype(np.float32)
    depth[3, 4] = np.nan
    grasps = np.column_stack(
        [rng.uniform(10, 50, (3, 2)), rng.uniform(10, 30, (3, 2)), rng.uniform(-90, 90, 3)]
    )
    return rgb, depth, grasps


def test_written_samples_read_back(tmp_path):
    rng = np.random.default_rng(0)
    written = {}
    for image_id, obj in ((100, "mug"), (101, "mug"), (250, "banana")):
        rgb, depth, grasps = _sample(rng)
        write_sample(tmp_path, image_id, rgb, depth, grasps, grasps[:1], object_id=obj)
        written[image_id] = (rgb, depth, grasps)
    dataset = CornellDataset(tmp_path)
    assert dataset.image_ids == (100, 101, 250)
    assert dataset.object_ids == ("mug", "mug", "banana")
    for index, image_id in enumerate(dataset.image_ids):
        sample = dataset[index]
        rgb, depth, grasps = written[image_id]
        np.testing.assert_array_equal(sample.rgb, rgb)
        np.testing.assert_array_equal(sample.depth_m, depth)  # NaN compares equal here
        assert np.isnan(sample.depth_m[3, 4]) and sample.depth_m.dtype == np.float32
        np.testing.assert_allclose(sample.grasps[:, :4], grasps[:, :4], atol=1e-5)
        np.testing.assert_allclose(
            angle_difference_deg(sample.grasps[:, 4], grasps[:, 4]), 0, atol=1e-5
        )
        assert sample.negative_grasps.shape == (1, 5)
    assert (tmp_path / "pcd0100d.tiff").is_file() and (tmp_path / "pcd0250cpos.txt").is_file()


def test_rectangles_with_nan_are_skipped(tmp_path):
    path = tmp_path / "pcd0100cpos.txt"
    path.write_text(REFERENCE_LINES + "NaN 3\n4 5\n6 7\n8 9\n" + REFERENCE_LINES + "\n")
    rects = read_rectangles(path)
    assert rects.shape == (2, 5)
    assert rects[0, 2] == pytest.approx(np.hypot(56, 4.3))
    assert rects[0, 4] == pytest.approx(-4.39, abs=0.005)
    path.write_text(REFERENCE_LINES + "1 2\n")
    with pytest.raises(UserError, match="4 lines"):
        read_rectangles(path)


def test_rectangle_files_round_trip(tmp_path):
    rects = np.array([[40.0, 30.0, 50.0, 20.0, 35.0], [10.0, 12.0, 8.0, 4.0, -89.0]])
    write_rectangles(tmp_path / "r.txt", rects)
    np.testing.assert_allclose(read_rectangles(tmp_path / "r.txt"), rects, atol=1e-5)


def _write_pcd(path, points):
    header = [
        "# .PCD v.7 - Point Cloud Data file format",
        "FIELDS x y z rgb index",
        "SIZE 4 4 4 4 4",
        "TYPE F F F F U",
        "COUNT 1 1 1 1 1",
        f"WIDTH {len(points)}",
        "HEIGHT 1",
        "POINTS {len(points)}",
        "DATA ascii",
    ]
    rows = [f"{x} {y} {z} 4.2108e+06 {i}" for x, y, z, i in points]
    path.write_text("\n".join(header + rows) + "\n")


def test_pcd_becomes_depth_when_no_tiff(tmp_path):
    rng = np.random.default_rng(1)
    rgb, _, grasps = _sample(rng, h=4, w=5)
    write_sample(tmp_path, 7, rgb, np.zeros((4, 5)), grasps)
    (tmp_path / "pcd0007d.tiff").unlink()
    # index = row * 5 + col; millimetres; depth = |(x, y, z)| in metres.
    _write_pcd(tmp_path / "pcd0007.txt", [(30.0, 40.0, 1200.0, 0), (0.0, 0.0, 800.0, 13)])
    depth = CornellDataset(tmp_path)[0].depth_m
    assert depth[0, 0] == pytest.approx(np.sqrt(30**2 + 40**2 + 1200**2) / 1000, rel=1e-6)
    assert depth[2, 3] == pytest.approx(0.8)
    assert np.isnan(depth).sum() == 18
    with pytest.raises(UserError, match="no PCD header"):
        (tmp_path / "bad.txt").write_text("1 2 3\n")
        read_pcd_depth(tmp_path / "bad.txt", (4, 5), 0.001)


def test_reader_errors_say_what_is_wrong(tmp_path):
    with pytest.raises(UserError, match="does not exist"):
        CornellDataset(tmp_path / "nowhere")
    with pytest.raises(UserError, match=r"no Cornell images \(pcdXXXXr.png\)"):
        CornellDataset(tmp_path)
    rgb, depth, grasps = _sample(np.random.default_rng(2))
    write_sample(tmp_path, 3, rgb, depth, grasps)
    (tmp_path / "pcd0003d.tiff").unlink()
    with pytest.raises(UserError, match="has no depth"):
        CornellDataset(tmp_path)[0]


def test_cornell_subfolders_and_mapping_with_descriptions(tmp_path):
    rng = np.random.default_rng(3)
    for folder, image_id in (("01", 100), ("02", 200)):
        rgb, depth, grasps = _sample(rng)
        write_sample(tmp_path / folder, image_id, rgb, depth, grasps)
        (tmp_path / folder / "z.txt").unlink()
    (tmp_path / "processedData").mkdir()
    (tmp_path / "processedData" / "z.txt").write_text("100 4 red mug\n200 9 banana, ripe\n")
    dataset = CornellDataset(tmp_path)
    assert dataset.image_ids == (100, 200) and dataset.object_ids == ("4", "9")
