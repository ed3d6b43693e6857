"""Packaging beyond pyproject.toml: the shipped top-level folders as package data.

``scenes/``, ``assets/``, ``policies/`` and ``results/baselines/`` stay where the design card
puts them, at the repository's top level; a regular (non-editable) install copies them into
the package as ``simgrasp/_shipped/<folder>``, where :func:`simgrasp.resources.shipped_dir`
finds them. An editable install reads them in place.
"""

from setuptools import find_packages, setup

#: Shipped folder -> the files it carries (globs relative to the folder).
SHIPPED = {
    "scenes": ["*.xml"],
    "assets": ["objects/manifest.json", "objects/*/*.obj"],
    "policies": ["*.pt", "*.md"],
    "results/baselines": ["*.json", "clutter/*.json"],
}


def _package(folder: str) -> str:
    return "simgrasp._shipped." + folder.replace("/", ".")


setup(
    packages=find_packages(include=["simgrasp", "simgrasp.*"]) + [_package(f) for f in SHIPPED],
    package_dir={"": ".", **{_package(f): f for f in SHIPPED}},
    package_data={_package(f): globs for f, globs in SHIPPED.items()},
)
