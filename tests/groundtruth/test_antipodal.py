"""The antipodal grasp sampler against shapes whose grasps are known in closed form."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from trimesh.transformations import euler_matrix

from simgrasp.groundtruth.antipodal import AntipodalGrasps, sample_antipodal_grasps
from simgrasp.objects import load_library

BOX_EXTENTS_M = np.array([0.03, 0.05, 0.07])


def _box_grasps(max_width_m: float = 0.10, seed: int = 0) -> AntipodalGrasps:
    box = trimesh.creation.box(BOX_EXTENTS_M)
    return sample_antipodal_grasps(box, np.random.default_rng(seed), 400, max_width_m, 0.5)


def test_box_grasps_span_its_sides_along_its_axes():
    grasps = _box_grasps()
    # A ray along a face's inward normal crosses the box parallel to one axis, so every
    # sample is antipodal (quality 1) and its width is that side's length.
    assert len(grasps) == 400
    along = np.argmax(np.abs(grasps.axis), axis=1)  # (K,) which axis each grasp is along
    np.testing.assert_allclose(np.abs(grasps.axis).max(axis=1), 1.0, atol=1e-9)
    np.testing.assert_allclose(grasps.width_m, BOX_EXTENTS_M[along], atol=1e-9)
    np.testing.assert_allclose(grasps.quality, 1.0, atol=1e-9)
    assert set(along) == {0, 1, 2}
    # Contacts lie on opposite faces: their coordinates along the axis are -/+ half a side.
    k = np.arange(len(grasps))
    np.testing.assert_allclose(
        np.abs(grasps.contact_a[k, along]), BOX_EXTENTS_M[along] / 2, atol=1e-9
    )
    np.testing.assert_allclose(grasps.contact_a[k, along], -grasps.contact_b[k, along], atol=1e-9)
    np.testing.assert_allclose(grasps.centre[k, along], 0.0, atol=1e-9)
    np.testing.assert_allclose(np.einsum("ij,ij->i", grasps.normal_a, grasps.axis), -1.0)
    np.testing.assert_allclose(np.einsum("ij,ij->i", grasps.normal_b, grasps.axis), 1.0)


def test_box_grasps_wider_than_the_gripper_are_dropped():
    grasps = _box_grasps(max_width_m=0.06)
    assert len(grasps) > 0
    assert np.all(grasps.width_m <= 0.06)
    assert not np.any(np.isclose(grasps.width_m, 0.07))


def test_sphere_grasps_are_diameters():
    radius = 0.04
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=radius)
    grasps = sample_antipodal_grasps(sphere, np.random.default_rng(1), 300, 0.10, 0.3)
    assert len(grasps) >= 290
    # The facets' chords shorten a diameter by at most r (1 - cos(edge / r)) ~ 0.2 mm here.
    np.testing.assert_allclose(grasps.width_m, 2 * radius, atol=5e-4)
    # The jaws' midpoint sits on the chord's middle: on the diameter's plane through the
    # centre, at most one facet (edge ~ 2.5 mm) off the centre sideways.
    along = np.einsum("ij,ij->i", grasps.centre, grasps.axis)
    np.testing.assert_allclose(along, 0.0, atol=5e-4)
    assert np.linalg.norm(grasps.centre, axis=1).max() < 2.5e-3


def _wedge(angle_deg: float) -> trimesh.Trimesh:
    """A prism 4 cm deep (y) over a right triangle in x-z: legs 6 cm along x and
    6 cm * tan(angle) along z, so the slanted face's normal is ``angle_deg`` from +z."""
    height = 0.06 * np.tan(np.radians(angle_deg))
    profile = trimesh.path.polygons.Polygon([(0, 0), (0.06, 0), (0, height)])
    prism = trimesh.creation.extrude_polygon(profile, 0.04)  # x-y triangle, extruded in z
    return prism.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))


def test_friction_cone_decides_which_pairs_are_antipodal():
    wedge = _wedge(30.0)  # bottom to slanted face: 30 deg; vertical face to it: 60 deg
    tight = sample_antipodal_grasps(wedge, np.random.default_rng(0), 600, 0.2, 0.5)
    # tan 30 = 0.577 > 0.5: only the two parallel triangle caps (4 cm apart, along y) remain.
    assert len(tight) > 0
    np.testing.assert_allclose(np.abs(tight.axis[:, 1]), 1.0, atol=1e-9)
    np.testing.assert_allclose(tight.width_m, 0.04, atol=1e-9)
    loose = sample_antipodal_grasps(wedge, np.random.default_rng(0), 600, 0.2, 0.7)
    slanted = np.abs(loose.axis[:, 1]) < 0.5
    assert slanted.any()
    # tan 30 < 0.7 < tan 60: the new pairs join the bottom and the slanted face at 30 deg,
    # squeezing along the bottom's normal (z) or the slanted face's (30 deg from z).
    np.testing.assert_allclose(loose.quality[slanted], np.cos(np.radians(30.0)), atol=1e-9)
    cos_z = np.abs(loose.axis[slanted, 2])
    assert np.all(np.isclose(cos_z, 1.0) | np.isclose(cos_z, np.cos(np.radians(30.0))))
    assert np.isclose(cos_z, 1.0).any() and np.isclose(cos_z, np.cos(np.radians(30.0))).any()


def test_same_seed_same_grasps_other_seed_other_grasps():
    a, b, c = _box_grasps(seed=3), _box_grasps(seed=3), _box_grasps(seed=4)
    for name in AntipodalGrasps.__dataclass_fields__:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert not np.array_equal(a.contact_a, c.contact_a)


def test_transformed_round_trip_and_invariants():
    """Invariant: ``g.transformed(T).transformed(inv(T)) == g``; widths and qualities are
    unchanged and points move as the mesh does."""
    grasps = _box_grasps()
    T = euler_matrix(0.3, -0.2, 1.1)
    T[:3, 3] = [0.5, -0.1, 0.8]
    moved = grasps.transformed(T)
    back = moved.transformed(np.linalg.inv(T))
    for name in AntipodalGrasps.__dataclass_fields__:
        np.testing.assert_allclose(getattr(back, name), getattr(grasps, name), atol=1e-12)
    np.testing.assert_allclose(
        np.linalg.norm(moved.contact_b - moved.contact_a, axis=1), grasps.width_m, atol=1e-12
    )
    box = trimesh.creation.box(BOX_EXTENTS_M).apply_transform(T)
    assert np.all(np.abs(trimesh.proximity.signed_distance(box, moved.contact_a)) < 1e-9)


@pytest.mark.parametrize("asset", load_library().assets, ids=lambda a: a.name)
def test_every_library_object_has_grasps_the_gripper_can_take(asset):
    mesh = trimesh.load(asset.visual_mesh, force="mesh")
    grasps = sample_antipodal_grasps(mesh, np.random.default_rng(0), 400, 0.085, 0.5)
    assert len(grasps) >= 20
    # Some can be taken from above: jaws closing roughly horizontally (axis within 30 deg of
    # the table plane).
    assert np.count_nonzero(np.abs(grasps.axis[:, 2]) <= 0.5) >= 10
