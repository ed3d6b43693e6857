"""The benchmark's object library, read from the committed manifest."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from simgrasp.errors import UserError
from simgrasp.objects.asset import ObjectAsset
from simgrasp.objects.manifest import LIBRARY_DIR, asset_from_record, read_manifest

#: Selection words besides object and category names.
SPLIT_WORDS = ("all", "familiar", "unseen")


@dataclass(frozen=True)
class ObjectLibrary:
    """The library's objects, in the paper's table order (familiar first, by category)."""

    assets: tuple[ObjectAsset, ...]

    def names(self) -> list[str]:
        """Every object name, in library order."""
        return [a.name for a in self.assets]

    def categories(self) -> list[str]:
        """Every category, in library order."""
        return list(dict.fromkeys(a.category for a in self.assets))

    def get(self, name: str) -> ObjectAsset:
        """The object called ``name``; a UserError lists the valid names otherwise."""
        for asset in self.assets:
            if asset.name == name:
                return asset
        raise UserError(f"unknown object {name!r}; valid objects: {', '.join(self.names())}")

    def select(self, spec: str) -> list[ObjectAsset]:
        """The objects that ``spec`` names, in library order, without repeats.

        ``spec`` is a comma-separated list of terms, each ``all``, a split (``familiar``,
        ``unseen``), a category (``fruits``, ...) or an object name, e.g.
        ``"unseen"`` or ``"banana,wrench"``.
        """
        terms = [t.strip() for t in spec.split(",") if t.strip()]
        if not terms:
            raise UserError(f"no objects selected by {spec!r}; {self._valid_terms()}")
        chosen: dict[str, ObjectAsset] = {}
        for term in terms:
            matches = [a for a in self.assets if term in ("all", a.split, a.category, a.name)]
            if not matches:
                raise UserError(f"unknown object {term!r}; {self._valid_terms()}")
            chosen.update((a.name, a) for a in matches)
        return [a for a in self.assets if a.name in chosen]

    def _valid_terms(self) -> str:
        return (
            f"valid: {', '.join(SPLIT_WORDS)}, a category ({', '.join(self.categories())}) "
            f"or object names ({', '.join(self.names())}), comma-separated"
        )


def load_library(directory: Path = LIBRARY_DIR) -> ObjectLibrary:
    """The library described by ``directory/manifest.json`` (by default the package's
    ``assets/objects``, found from this file, never from the working directory)."""
    return ObjectLibrary(tuple(asset_from_record(r, directory) for r in read_manifest(directory)))
