"""Which code made a result, and where: the git revision of the checkout simgrasp runs
from, and the machine."""

from __future__ import annotations

import os
import platform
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


def machine_description() -> str:
    """The CPU model and core count of this machine, e.g. ``"AMD EPYC 7B13, 2 cores"``
    (timings name the machine they were measured on)."""
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, {os.cpu_count() or 1} cores"
