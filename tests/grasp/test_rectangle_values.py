"""The rectangle's value types and 3D corners by hand values: GraspRectangle's conversions,
grasp_corners_3d's order and sizes, and Detections' selection rules at their edges."""

from __future__ import annotations

import numpy as np
import pytest

from simgrasp.grasp.rectangle import (
    Detections,
    GraspRectangle,
    grasp_corners_3d,
    jaw_axis,
    rectangle_corners,
    rectangles_from_corners,
    wrap_angle_deg,
)


def test_grasp_rectangle_conversions_by_hand():
    g = GraspRectangle(10.0, 20.0, 30.0, 8.0, 0.0)
    np.testing.assert_array_equal(g.to_array(), [10.0, 20.0, 30.0, 8.0, 0.0])
    assert g.to_array().dtype == np.float64
    assert g.as_dict() == {"x": 10.0, "y": 20.0, "w": 30.0, "h": 8.0, "theta_deg": 0.0}
    # theta 0: the jaw (w) edge along +x, the plate (h) edge along +y (image y points down)
    np.testing.assert_array_equal(
        g.corners(), [[-5.0, 16.0], [25.0, 16.0], [25.0, 24.0], [-5.0, 24.0]]
    )
    assert g.corners().shape == (4, 2)


def test_grasp_rectangle_from_array_reads_five_values_and_wraps():
    g = GraspRectangle.from_array(np.array([[1, 2, 3, 4, 270]], dtype=np.int64))
    assert g == GraspRectangle(1.0, 2.0, 3.0, 4.0, -90.0)
    assert all(isinstance(v, float) for v in g.as_dict().values())
    assert GraspRectangle.from_array(np.array([1.0, 2.0, 3.0, 4.0, 89.5])).theta_deg == 89.5
    with pytest.raises(ValueError):
        GraspRectangle.from_array(np.zeros(6))


def test_the_jaw_axis_turns_counter_clockwise_as_seen():
    np.testing.assert_allclose(jaw_axis(0.0), [1.0, 0.0])
    np.testing.assert_allclose(jaw_axis(90.0), [0.0, -1.0], atol=1e-15)  # up in the image
    np.testing.assert_allclose(jaw_axis(np.array([30.0, -30.0])), [
        [np.sqrt(3) / 2, -0.5], [np.sqrt(3) / 2, 0.5]
    ])  # fmt: skip


def test_rectangle_corners_by_hand_at_90_degrees():
    corners = rectangle_corners(np.array([[0.0, 0.0, 4.0, 2.0, 90.0]]))[0]
    # u = (0, -1) (jaw up), v = (1, 0): p0 = -u*2 - v*1 = (-1, 2), p1 = (-1, -2), ...
    np.testing.assert_allclose(corners, [[-1.0, 2.0], [-1.0, -2.0], [1.0, -2.0], [1.0, 2.0]],
                               atol=1e-15)  # fmt: skip


def test_grasp_corners_3d_by_hand():
    centre = np.array([[0.5, 0.2, 0.1]])
    jaw, plate = np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]])
    corners = grasp_corners_3d(centre, jaw, plate, 0.04, 0.02)
    assert corners.shape == (1, 4, 3)
    expected = [[0.48, 0.19, 0.1], [0.52, 0.19, 0.1], [0.52, 0.21, 0.1], [0.48, 0.21, 0.1]]
    np.testing.assert_allclose(corners[0], expected, atol=1e-15)


def test_grasp_corners_3d_take_one_width_per_grasp():
    centre = np.zeros((2, 3))
    jaw = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    plate = np.array([[0.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
    corners = grasp_corners_3d(centre, jaw, plate, np.array([0.02, 0.06]), 0.01)
    np.testing.assert_allclose(np.linalg.norm(corners[:, 1] - corners[:, 0], axis=1), [0.02, 0.06])
    np.testing.assert_allclose(np.linalg.norm(corners[:, 2] - corners[:, 1], axis=1), [0.01, 0.01])
    np.testing.assert_allclose(corners[1, 1], [0.0, -0.005, 0.03])


def test_grasp_corners_3d_projected_give_the_image_rectangle():
    # Seen straight down by a pinhole (f = 500 px at 1 m, x right, y down in the image, so the
    # camera's y axis is the world's -y): jaw along the world x axis turned by 20 degrees.
    t = np.deg2rad(20.0)
    jaw = np.array([[np.cos(t), np.sin(t), 0.0]])
    plate = np.array([[-np.sin(t), np.cos(t), 0.0]])
    corners = grasp_corners_3d(np.array([[0.1, -0.05, 0.0]]), jaw, plate, 0.08, 0.02)[0]
    image = np.column_stack([320 + 500 * corners[:, 0], 240 - 500 * corners[:, 1]])
    rect = rectangles_from_corners(image[None])[0]
    np.testing.assert_allclose(rect, [370.0, 265.0, 40.0, 10.0, 20.0], atol=1e-9)


def test_detections_keep_only_scores_strictly_above():
    detections = Detections(np.zeros((3, 5)), np.array([0.5, 0.7, 0.3]))
    np.testing.assert_array_equal(detections.above(0.5).scores, [0.7])
    np.testing.assert_array_equal(detections.above(0.3 - 1e-12).scores, [0.7, 0.5, 0.3])
    assert len(detections.above(0.7)) == 0


def test_detections_sort_stably_and_refuse_mismatched_lengths():
    rects = np.array([[float(i), 0.0, 1.0, 1.0, 0.0] for i in range(4)])
    detections = Detections(rects, np.array([0.5, 0.9, 0.5, 0.9]))
    np.testing.assert_array_equal(detections.rects[:, 0], [1.0, 3.0, 0.0, 2.0])  # ties in order
    assert detections.rects.dtype == np.float64 and detections.scores.dtype == np.float64
    with pytest.raises(ValueError, match="3 rectangles but 2 scores"):
        Detections(np.zeros((3, 5)), np.zeros(2))
    empty = Detections.empty()
    assert empty.rects.shape == (0, 5) and empty.scores.shape == (0,)


def test_detections_index_like_a_container():
    rects = np.array([[float(i), 0.0, 1.0, 1.0, 0.0] for i in range(4)])
    detections = Detections(rects, np.array([0.4, 0.3, 0.2, 0.1]))
    np.testing.assert_array_equal(detections[0].rects[:, 0], [0.0])
    np.testing.assert_array_equal(detections[2].rects[:, 0], [2.0])
    np.testing.assert_array_equal(detections[-1].rects[:, 0], [3.0])
    np.testing.assert_array_equal(detections[np.int64(1)].scores, [0.3])
    np.testing.assert_array_equal(detections[1:3].scores, [0.3, 0.2])
    np.testing.assert_array_equal(detections.top(2).scores, [0.4, 0.3])


def test_wrap_gives_a_python_float_for_a_scalar_and_float64_for_arrays():
    assert type(wrap_angle_deg(3.0)) is float and wrap_angle_deg(3.0) == 3.0
    assert type(wrap_angle_deg(np.float64(100.0))) is float
    wrapped = wrap_angle_deg(np.array([270, 45, -91]))  # integers in, degrees out
    assert wrapped.dtype == np.float64
    np.testing.assert_array_equal(wrapped, [-90.0, 45.0, 89.0])


def test_value_types_hold_float64_whatever_they_are_given():
    assert GraspRectangle(1, 2, 3, 4, 5).to_array().dtype == np.float64  # type: ignore[arg-type]
    detections = Detections(np.ones((2, 5), dtype=np.int64), np.array([1, 0]))
    assert detections.rects.dtype == np.float64 and detections.scores.dtype == np.float64
    column = Detections(np.zeros((3, 5)), np.array([[0.2], [0.9], [0.5]]))  # scores (3, 1)
    assert column.scores.shape == (3,)
    np.testing.assert_array_equal(column.scores, [0.9, 0.5, 0.2])


def test_detections_sort_ties_stably_beyond_the_small_array_case():
    # 60 detections in three tied score groups: within each, the given order is kept (an
    # unstable sort, such as quicksort on more than 16 elements, reorders them)
    rng = np.random.default_rng(5)
    scores = rng.choice([0.2, 0.5, 0.9], size=60)
    rects = np.column_stack([np.arange(60.0), np.zeros((60, 4))])
    detections = Detections(rects, scores)
    for score in (0.9, 0.5, 0.2):
        kept = detections.rects[detections.scores == score, 0]
        np.testing.assert_array_equal(kept, np.flatnonzero(scores == score))
