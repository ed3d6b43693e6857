"""Where the files simgrasp ships are: ``scenes/``, ``assets/``, ``policies/`` and
``results/baselines/``.

In a checkout (the editable install the README uses) they are the repository's top-level
folders beside the package. A regular ``pip install .`` copies them into the package as
``simgrasp/_shipped/<folder>`` (``setup.py`` maps them). :func:`shipped_dir` finds either
from the package's own location, never from the working directory.
"""

from __future__ import annotations

from pathlib import Path

#: The folders simgrasp ships, relative to the repository root.
SHIPPED_FOLDERS = ("scenes", "assets", "policies", "results/baselines")

_PACKAGE_DIR = Path(__file__).resolve().parent
#: Where a regular install puts them.
INSTALLED_ROOT = _PACKAGE_DIR / "_shipped"
#: Where they are in a checkout.
CHECKOUT_ROOT = _PACKAGE_DIR.parent


def shipped_dir(name: str) -> Path:
    """The folder ``name`` (one of :data:`SHIPPED_FOLDERS`) of this installation.

    Raises:
        ValueError: ``name`` is not a shipped folder.
        FileNotFoundError: neither an installed nor a checkout copy exists (a broken install).
    """
    if name not in SHIPPED_FOLDERS:
        raise ValueError(f"{name!r} is not one of the shipped folders {SHIPPED_FOLDERS}")
    for root in (INSTALLED_ROOT, CHECKOUT_ROOT):
        if (root / name).is_dir():
            return root / name
    raise FileNotFoundError(
        f"simgrasp's {name}/ folder is missing (looked in {INSTALLED_ROOT} and {CHECKOUT_ROOT}); "
        "reinstall simgrasp"
    )
