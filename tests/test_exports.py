"""Every public name of every package's ``__all__`` imports."""

import importlib

import pytest

PACKAGES = [
    "simgrasp",
    "simgrasp.analysis",
    "simgrasp.bench",
    "simgrasp.control",
    "simgrasp.data",
    "simgrasp.datagen",
    "simgrasp.detectors.oriented_anchor",
    "simgrasp.detectors.ggcnn",
    "simgrasp.grasp",
    "simgrasp.policies",
    "simgrasp.objects",
    "simgrasp.objects.generators",
    "simgrasp.objects.shapes",
]


@pytest.mark.parametrize("package", PACKAGES)
def test_all_names_import(package):
    module = importlib.import_module(package)
    assert module.__all__ and len(set(module.__all__)) == len(module.__all__)
    for name in module.__all__:
        assert getattr(module, name) is not None, name
