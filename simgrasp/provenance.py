"""Which code made a result: the git revision of the checkout simgrasp runs from."""

from __future__ import annotations

import subprocess
from pathlib import Path

#: The checkout (or installed package folder) whose revision is asked for.
_PACKAGE_DIR = Path(__file__).resolve().parent


def git_revision() -> str | None:
    """``git describe --always --dirty`` of the checkout this package runs from, or None (an
    installed package, or no git)."""
    try:
        result = subprocess.run(
            ["git", "describe", "--always", "--dirty"],
            cwd=_PACKAGE_DIR,
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return result.stdout.strip() or None
