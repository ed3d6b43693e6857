"""Reading torch files without running their code: tensors and plain containers only."""

from __future__ import annotations

import pickle
import re
from pathlib import Path

import torch

from simgrasp.errors import UserError


class UnsafeFileError(UserError):
    """A torch file that is not plain tensors and containers: loading it would run code."""


def load_tensors(path: Path) -> object:
    """``torch.load`` of ``path`` restricted to tensors and plain containers.

    Raises:
        UnsafeFileError: the file's pickle asks for other objects (code would run); it is
            refused without running any of it.
    """
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as error:
        # torch names the refused object ("Unsupported global: GLOBAL io.open ...", or
        # "Trying to load unsupported GLOBAL posix.system whose module posix is blocked").
        refused = re.search(r"(?:Unsupported global:|unsupported) GLOBAL (\S+)", str(error))
        if refused is not None:
            raise UnsafeFileError(
                f"{path} is not a plain-tensor file: unpickling it would call "
                f"{refused.group(1)} (it could run code), so it was refused"
            ) from None
        # A raw pickle (no torch zip archive) the safe loader cannot follow ("Unsupported
        # operand 149"): refused unread, it may be hostile. Anything else is damage.
        operand = re.search(r"Unsupported operand \d+", str(error))
        if operand is None or not _is_raw_pickle(path):
            raise
        raise UnsafeFileError(
            f"{path} is a raw pickle, not a torch file of plain tensors ({operand.group(0)}): "
            "it was refused without running any of it"
        ) from None


def _is_raw_pickle(path: Path) -> bool:
    """Whether ``path`` starts as a pickle of protocol 2 or later does (a torch file is a zip)."""
    with Path(path).open("rb") as f:
        return f.read(1) == pickle.PROTO
