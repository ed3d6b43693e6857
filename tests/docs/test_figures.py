"""Every measured figure in README.md and docs/ is the one its cited file holds.

The rule, line by line outside fenced code (a table row is a line): a line that quotes a
figure (a count ``N / M``, a decimal percentage ``86.7 %``, a p-value ``p = 0.38``, a timing
``0.47 s`` or ``26 ms``) links at least one committed file under ``results/``, and each of
its figures occurs in one of the files it links (whitespace ignored). A line that quotes the
paper says ``paper`` and links no result.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from tests.helpers import markdown_lines

ROOT = Path(__file__).resolve().parents[2]
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FIGURE = re.compile(
    r"\b\d+ ?/ ?\d+\b(?! ?(?:s|mm|m)\b)"  # a count: 208 / 240 (not a rate 2 / s)
    r"|\b\d+\.\d+ ?%"  # a decimal percentage
    r"|\bp ?[=<] ?\d[\d.e-]*"  # a p-value
    r"|\b\d+\.\d+ ?(?:s|ms)\b"  # a timing
)
LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")


def squeeze(text: str) -> str:
    return re.sub(r"\s+", "", text)


def prose_lines(path: Path) -> list[tuple[int, str]]:
    """``(line number, text)`` of the lines of ``path`` outside fenced code blocks."""
    return [(number, line) for number, line, fenced in markdown_lines(path) if not fenced]


def cited_files(path: Path, line: str) -> list[Path]:
    """The committed result files a line links (relative to the document)."""
    files = []
    for target in LINK.findall(line):
        file = (path.parent / target).resolve()
        if file.is_file() and ROOT / "results" in file.parents:
            files.append(file)
    return files


def problems(path: Path) -> list[str]:
    found = []
    for number, line in prose_lines(path):
        figures = FIGURE.findall(re.sub(r"\]\([^)]*\)", "]", line))  # not inside link targets
        if not figures:
            continue
        where = f"{path.relative_to(ROOT)}:{number}"
        files = cited_files(path, line)
        if not files:
            if "paper" not in line.lower():
                found.append(f"{where}: {figures} cite no committed results file")
            continue
        texts = [squeeze(file.read_text()) for file in files]
        for figure in figures:
            if not any(squeeze(figure) in text for text in texts):
                names = ", ".join(str(f.relative_to(ROOT)) for f in files)
                found.append(f"{where}: {figure!r} is not in {names}")
    return found


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: p.name)
def test_every_figure_is_in_the_file_it_cites(document: Path) -> None:
    assert problems(document) == []


def test_the_checker_catches_a_figure_its_file_does_not_hold(tmp_path: Path) -> None:
    cited = ROOT / "results" / "main" / "default" / "table.md"
    held = re.search(r"\d+ / \d+", cited.read_text())
    assert held is not None
    link = "../results/main/default/table.md"
    good = f"{held.group(0)} ([table]({link}))"
    count, total = map(int, held.group(0).split(" / "))
    wrong = f"{count + 1} / {total} ([table]({link}))"
    page = ROOT / "docs" / "_checker_probe.md"
    page.parent.mkdir(exist_ok=True)
    try:
        page.write_text(f"{good}\n{wrong}\nuncited 12.5 %\nthe paper's 90.0 %\n")
        assert [p.split(": ", 1)[1] for p in problems(page)] == [
            f"'{count + 1} / {total}' is not in results/main/default/table.md",
            "['12.5 %'] cite no committed results file",
        ]
    finally:
        page.unlink()


def test_readme_is_a_front_door() -> None:
    assert len((ROOT / "README.md").read_text().splitlines()) <= 300
