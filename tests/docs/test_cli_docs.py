"""The README and docs/ name only flags the CLI has, and every choice ``--help`` offers works.

Commands are read from fenced code and inline code: ``simgrasp CMD [SUB] ... --flag``; each
``--flag`` must be an option of that (sub)command's parser.
"""

from __future__ import annotations

import argparse
import re
import shlex
from pathlib import Path

import pytest

from simgrasp.cli.main import build_parser
from tests.helpers import markdown_lines

ROOT = Path(__file__).resolve().parents[2]
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
COMMAND = re.compile(r"simgrasp ([a-z][\w-]*)([^`\n|;&#]*)")


def subcommand(parser: argparse.ArgumentParser, name: str) -> argparse.ArgumentParser | None:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices.get(name)
    return None


def command_parser(words: list[str]) -> tuple[argparse.ArgumentParser, list[str]] | None:
    """The parser of ``simgrasp words...`` (descending into sub-commands) and the words left."""
    parser = subcommand(build_parser(words), words[0])
    if parser is None:
        return None
    words = words[1:]
    while words and (nested := subcommand(parser, words[0])) is not None:
        parser, words = nested, words[1:]
    return parser, words


def code_of(path: Path) -> list[tuple[int, str]]:
    """``(line number, code)``: fenced code lines whole, inline code spans of the others."""
    found = []
    for number, line, fenced in markdown_lines(path):
        if fenced:  # a shell comment is prose
            found.append((number, re.sub(r"(^|\s)#.*", "", line)))
        else:
            found += [(number, span) for span in re.findall(r"`([^`]+)`", line)]
    return found


def documented_commands() -> list[tuple[str, list[str]]]:
    found = []
    for path in DOCUMENTS:
        for number, code in code_of(path):
            for name, rest in COMMAND.findall(code):
                try:
                    words = [name, *shlex.split(rest.replace("...", ""))]
                except ValueError:
                    words = [name, *rest.split()]
                found.append((f"{path.name}:{number}", words))
    return found


def test_the_documents_name_commands() -> None:
    assert len(documented_commands()) >= 20


@pytest.mark.parametrize("where,words", documented_commands(), ids=lambda v: str(v)[:60])
def test_every_documented_flag_exists(where: str, words: list[str]) -> None:
    found = command_parser(words)
    assert found is not None, f"{where}: no command {words[0]!r}"
    parser, rest = found
    options = {s for action in parser._actions for s in action.option_strings}
    flags = [w.split("=", 1)[0] for w in rest if w.startswith("--")]
    assert [f for f in flags if f not in options] == [], f"{where}: {' '.join(words)}"


def _choices(command: str) -> list[tuple[str, str]]:
    parser = subcommand(build_parser([command]), command)
    assert parser is not None
    return [
        (action.option_strings[0], str(choice))
        for action in parser._actions
        if action.option_strings and action.choices
        for choice in action.choices
    ]


@pytest.mark.parametrize("flag,choice", _choices("run"))
def test_every_choice_of_run_builds_a_trial_configuration(flag: str, choice: str) -> None:
    from simgrasp.cli.sim_commands import _trial_config

    clutter = ["--protocol", "clutter"] if flag == "--arrangement" else []
    args = build_parser(["run"]).parse_args(["run", flag, choice, *clutter])
    config = _trial_config(args)
    assert config is not None


def test_every_perturbation_knob_is_offered_and_builds() -> None:
    from simgrasp.cli.sim_commands import _trial_config
    from simgrasp.sim.perturbation import PERTURBATION_KNOBS

    parser = subcommand(build_parser(["run"]), "run")
    assert parser is not None
    text = parser.format_help().replace("\n", " ")
    for name in PERTURBATION_KNOBS:
        assert f"'{name}'" in text
        args = build_parser(["run"]).parse_args(["run", "--perturb", name])
        assert _trial_config(args).perturbations == PERTURBATION_KNOBS[name]
