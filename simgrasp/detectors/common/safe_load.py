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
        # torch names the refused object ("Unsupported global: GLOBAL io.open ..."); other
        # unpickling errors ("Unsupported operand") are damaged files, for the caller.
        refused = re.search(r"Unsupported global: GLOBAL (\S+)", str(error))
        if refused is None:
            raise
        raise UnsafeFileError(
            f"{path} is not a plain-tensor file: unpickling it would call {refused.group(1)} "
            "(it could run code), so it was refused"
        ) from None
