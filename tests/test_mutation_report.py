"""The committed mutation report (results/mutation/, issue 34) is current: every target's
score was measured on the source the target has now, and report.md is the rendering of
report.json. mutmut itself is not run here (about an hour on 2 cores): a change to a
verdict-critical module fails this test until ``scripts/mutation.sh TARGET`` is run again."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _mutation_script():
    spec = importlib.util.spec_from_file_location("mutation", ROOT / "scripts" / "mutation.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while they are built
    spec.loader.exec_module(module)
    return module


def test_every_target_was_scored_on_its_current_source() -> None:
    mutation = _mutation_script()
    report = json.loads(mutation.REPORT_JSON.read_text())
    stale = [
        f"{t.name} ({t.source}): run scripts/mutation.sh {t.name}"
        for t in mutation.TARGETS
        if report["targets"].get(t.name, {}).get("after", {}).get("source_sha256")
        != mutation.source_sha256(t)
    ]
    assert not stale, "mutation report stale for " + "; ".join(stale)


def test_the_markdown_report_is_rendered_from_the_json_one() -> None:
    mutation = _mutation_script()
    report = json.loads(mutation.REPORT_JSON.read_text())
    assert mutation.REPORT_MD.read_text() == mutation.markdown(report)


def test_every_target_scores_at_least_90_percent_of_its_non_equivalent_mutants() -> None:
    mutation = _mutation_script()
    report = json.loads(mutation.REPORT_JSON.read_text())
    scores = {name: entry["after"]["score"] for name, entry in report["targets"].items()}
    assert scores.keys() == {t.name for t in mutation.TARGETS}
    assert all(score >= 0.9 for score in scores.values()), scores
