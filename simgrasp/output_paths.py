"""Output paths checked before any work starts, so a bad ``--out`` costs a line, not a run."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from simgrasp.errors import UserError


def writable_folder(path: Path, option: str) -> Path:
    """``path`` as a folder this process can create or write in; nothing is created.

    The check probes the folder, or the nearest folder above it that exists, with a
    temporary file it removes again, so a command refused later (a bad policy, a missing
    object) leaves no empty folder behind. The work itself creates the folder.

    Args:
        path: the folder.
        option: the command-line option that named it, for the message (``"--out"``).

    Raises:
        UserError: ``path`` (or a folder above it) is a file, or it cannot be created or
            written in (read-only, no permission, a full disk, a pseudo file system).
    """
    path = Path(path).expanduser()
    for parent in (path, *path.parents):
        if parent.exists() and not parent.is_dir():
            raise UserError(f"{option} {path}: {parent} is a file, not a folder; give a folder")
    existing = next(p for p in (path, *path.parents) if p.is_dir())
    try:
        with tempfile.NamedTemporaryFile(dir=existing, prefix=".write-test-") as probe:
            probe.write(b"simgrasp")
            probe.flush()
            os.fsync(probe.fileno())
    except OSError as error:
        raise UserError(
            f"{option} {path}: cannot write there ({error.strerror or error}); choose another "
            "folder"
        ) from None
    return path


def writable_file(path: Path, option: str) -> Path:
    """``path`` as a file this process can create or replace (nothing is created).

    Raises:
        UserError: ``path`` is a folder, or its folder cannot be written in.
    """
    path = Path(path).expanduser()
    if path.is_dir():
        raise UserError(f"{option} {path} is a folder; give a file name")
    writable_folder(path.parent, option)
    if path.exists() and not os.access(path, os.W_OK):
        raise UserError(f"{option} {path}: the file is read-only; choose another file")
    return path


def write_text_atomically(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` (its folder created) through a temporary file and a rename,
    so that ``path`` is either its old or its new content, never a part of it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(f".{path.name}.partial")
    try:
        partial.write_text(text)
        os.replace(partial, path)
    finally:
        partial.unlink(missing_ok=True)
