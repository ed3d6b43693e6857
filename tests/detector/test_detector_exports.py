"""Every public name of the detector and data packages imports."""

import importlib

import pytest


@pytest.mark.parametrize("package", ["simgrasp.detector", "simgrasp.data"])
def test_all_names_import(package):
    module = importlib.import_module(package)
    assert module.__all__ and len(set(module.__all__)) == len(module.__all__)
    for name in module.__all__:
        assert getattr(module, name) is not None, name
