"""Helpers shared by the tests: small real objects written to a folder, rows to compare, and
the command line run in-process."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import trimesh

from simgrasp.cli.main import main
from simgrasp.objects.asset import ObjectAsset


def box_asset(folder: Path, size_m=(0.05, 0.05, 0.05), mass_kg: float = 0.2) -> ObjectAsset:
    """A box resting on its face, in the object-frame convention (footprint centred, z >= 0)."""
    mesh = trimesh.creation.box(extents=size_m)
    mesh.apply_translation([0.0, 0.0, size_m[2] / 2])
    path = folder / "box.obj"
    mesh.export(path)
    return ObjectAsset(
        name="test_box",
        category="containers",
        split="custom",
        mass_kg=mass_kg,
        material="plastic",
        visual_mesh=path,
        collision_meshes=(path,),
        size_m=tuple(float(s) for s in size_m),
        rgba=(0.8, 0.3, 0.2, 1.0),
    )


def records_without_timings(rows):
    """Trial records with their timings cleared: rows of two runs compare equal without them."""
    return [replace(r, timings={}) for r in rows]


def run_cli(capsys, *argv) -> tuple[int, str, str]:
    """``simgrasp ARGV...`` in this process: its exit code (argparse's usage errors included)
    and what it printed to stdout and stderr (``capsys`` is pytest's fixture)."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exit_:  # argparse's usage errors
        code = exit_.code
    out, err = capsys.readouterr()
    return code, out, err


def markdown_lines(path: Path) -> list[tuple[int, str, bool]]:
    """``(line number, text, inside a fenced code block)`` of the Markdown file ``path``,
    without the fence lines themselves."""
    lines, fenced = [], False
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        if line.lstrip().startswith("```"):
            fenced = not fenced
        else:
            lines.append((number, line, fenced))
    return lines
