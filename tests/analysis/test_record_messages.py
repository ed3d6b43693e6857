"""What a refused trial row is told, word for word: the type names, nested positions, the
40-character cut of a shown value, and the enum's JSON form (no change to the validation
itself; these pin its messages at their edges)."""

from __future__ import annotations

from typing import Any

import pytest

from simgrasp.analysis.record import TrialRecord, _expected, type_problem
from simgrasp.errors import UserError
from simgrasp.grasp.outcome import Failure


@pytest.mark.parametrize(
    ("value", "hint", "message"),
    [
        ("x", int, ": expected an integer, got a string 'x'"),
        (1.5, str, ": expected a string, got a number 1.5"),
        (None, int, ": expected an integer, got null None"),
        (True, float | None, ": expected a number or null, got a boolean True"),
        ({"a": 1}, list[float], ": expected a list of a number, got an object {'a': 1}"),
        (5, list[str], ": expected a list of a string, got an integer 5"),
        (5, dict[str, Any], ": expected an object of any value, got an integer 5"),
        ([1, "b"], list[float], "[1]: expected a number, got a string 'b'"),
        ({"k": "v"}, dict[str, float], ".k: expected a number, got a string 'v'"),
        ({1}, int, ": expected an integer, got set {1}"),  # not a JSON type: its Python name
        ((1, 2), str, ": expected a string, got tuple (1, 2)"),
    ],
)
def test_type_problems_name_the_expected_and_the_given_type(value, hint, message):
    assert type_problem(value, hint) == message


def test_a_shown_value_is_cut_after_40_characters():
    # repr of 38 letters is 40 characters: shown whole; of 39, 41: cut to 37 and "..."
    assert type_problem("a" * 38, int) == f": expected an integer, got a string '{'a' * 38}'"
    assert type_problem("a" * 39, int) == f": expected an integer, got a string '{'a' * 36}..."


def test_a_type_without_words_is_named_as_python_writes_it():
    assert _expected(tuple[int, int]) == "tuple[int, int]"


def test_a_row_that_is_no_object_is_refused_saying_what_it_is():
    with pytest.raises(UserError, match=r"^not a JSON object but a list \[1\]$"):
        TrialRecord.from_json([1])  # type: ignore[arg-type]


def test_a_failure_is_written_as_its_plain_string():
    row = TrialRecord("a", "b", "c", 0, 0, "p", "ideal", 0.1, failure=Failure.SLIPPED).to_json()
    assert row["failure"] == "slipped" and type(row["failure"]) is str
