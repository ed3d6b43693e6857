"""Hypothesis settings shared by the property tests: the same examples on every run (no
random seed, no example database, no per-example deadline), so a result never depends on
the machine's speed or on an earlier run, and mutation testing judges every mutant alike."""

from __future__ import annotations

from typing import Any

DETERMINISTIC: dict[str, Any] = {"derandomize": True, "database": None, "deadline": None}
