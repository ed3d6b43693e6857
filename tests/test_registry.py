"""The one registry type, and every registry of the project built on it."""

from __future__ import annotations

import pytest

from simgrasp.detectors.oriented_anchor.backbones import BACKBONES
from simgrasp.detectors.oriented_anchor.matching import MATCHERS
from simgrasp.errors import UserError
from simgrasp.objects.generators import GENERATORS
from simgrasp.objects.generators.training_families import TRAINING_FAMILIES
from simgrasp.policies import registry as policy_registry
from simgrasp.registry import Registry
from simgrasp.sim.depth_sensor import DEPTH_SENSORS


def test_a_registry_keeps_order_rejects_a_second_name_and_lists_the_valid_ones():
    colours: Registry[int] = Registry("colour")
    colours.register("red", 1)

    @colours.add("green")
    def green() -> int:
        return 2

    assert list(colours) == ["red", "green"] and len(colours) == 2
    assert colours["red"] == 1 and colours.lookup("green") is green and "red" in colours
    with pytest.raises(ValueError, match="colour 'red' is registered twice"):
        colours.register("red", 3)
    assert colours["red"] == 1  # not overwritten
    with pytest.raises(UserError, match=r"^unknown colour 'blue'; valid colours: red, green$"):
        colours.lookup("blue")


@pytest.mark.parametrize(
    ("registry", "message"),
    [
        (DEPTH_SENSORS, "unknown depth sensor 'x'; valid depth sensors: ideal, kinect"),
        (GENERATORS, "unknown object generator 'x'; valid object generators: colorful_box, cup"),
        (BACKBONES, "unknown backbone 'x'; valid backbones: resnet18, resnet50"),
        (MATCHERS, "unknown matching 'x'; valid matchings: angle, jaccard"),
        (TRAINING_FAMILIES, "unknown training family 'x'; valid training families: colorful_box"),
        (policy_registry._FACTORIES, "unknown policy 'x'; valid policies: "),
    ],
)
def test_every_registry_is_one_and_names_its_kind(registry, message):
    assert isinstance(registry, Registry) and len(registry) >= 2
    with pytest.raises(UserError) as error:
        registry.lookup("x")
    assert str(error.value).startswith(message)
