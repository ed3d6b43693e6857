"""Mutation testing of the verdict-critical modules with mutmut (issue 34).

Run by ``scripts/mutation.sh [--before] [TARGET ...]`` (all targets by default). For each
target (a module, or the functions of a module that decide a verdict) the working tree's
sources, tests and shipped folders are copied into ``build/mutation/<target>/``, mutmut
mutates the target's functions there, and each mutant is judged by the target's own test
files only (mutmut runs, of those, the tests that call the mutated function). The outcome of
every mutant goes to ``results/mutation/report.json``; ``report.md`` is written from it with
the score per target and every surviving mutant, each either explained (an equivalent
mutant: :data:`EQUIVALENT` says why) or listed as open.

``--before`` judges the same mutants with the target's test files as they were before issue
34 (``tests_before``) and stores that score beside the current one.

The score is ``killed / (mutants - equivalent)``; a timeout counts as killed (the mutant
made the tests hang, which mutmut reports as a failure), "no tests" as surviving.
"""

from __future__ import annotations

import argparse
import fnmatch
import hashlib
import json
import re
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / "build" / "mutation"
REPORT_DIR = ROOT / "results" / "mutation"
REPORT_JSON = REPORT_DIR / "report.json"
REPORT_MD = REPORT_DIR / "report.md"
#: Copied beside the package: what the tests read through ``simgrasp.resources``.
SHIPPED = ("scenes", "assets", "policies", "results/baselines", "setup.py", "pyproject.toml")


@dataclass(frozen=True)
class Target:
    """What is mutated and which tests judge it.

    Attributes:
        name: the target's name in the report and on the command line.
        source: the module's file, relative to the repository root.
        functions: ``fnmatch`` patterns of the mutated functions (mutmut's names without
            the ``x_`` prefix and ``__mutmut_N`` suffix; methods as ``xǁClassǁmethod``);
            ``("*",)`` for every function of the module.
        tests: the test files that judge it now.
        tests_before: the test files that judged it before issue 34.
    """

    name: str
    source: str
    functions: tuple[str, ...]
    tests: tuple[str, ...]
    tests_before: tuple[str, ...]


TARGETS = (
    Target(
        "success",
        "simgrasp/control/execution.py",
        ("grasp_succeeded", "judge_closing", "horizontal_drag_m"),
        ("tests/control/test_success_judgement.py", "tests/control/test_execution.py"),
        ("tests/control/test_execution.py",),
    ),
    Target(
        "rectangle",
        "simgrasp/grasp/rectangle.py",
        ("*",),
        (
            "tests/grasp/test_rectangle.py",
            "tests/grasp/test_rectangle_metric_boundaries.py",
            "tests/grasp/test_rectangle_properties.py",
            "tests/grasp/test_rectangle_values.py",
        ),
        ("tests/grasp/test_rectangle.py",),
    ),
    Target(
        "stats",
        "simgrasp/analysis/stats.py",
        ("*",),
        ("tests/analysis/test_stats.py", "tests/analysis/test_stats_boundaries.py"),
        ("tests/analysis/test_stats.py",),
    ),
    Target(
        "regression",
        "simgrasp/analysis/regression.py",
        ("judge", "outcomes_of", "xǁVerdictǁ*"),
        ("tests/analysis/test_regression.py", "tests/analysis/test_regression_boundary.py"),
        ("tests/analysis/test_regression.py",),
    ),
    Target(
        "clutter_regression",
        "simgrasp/analysis/clutter_regression.py",
        ("judge_scenes", "xǁSceneVerdictǁ*"),
        ("tests/analysis/test_clutter_regression.py",),
        ("tests/analysis/test_clutter_regression.py",),  # written with the module (issue 31)
    ),
    Target(
        "coding",
        "simgrasp/detectors/oriented_anchor/coding.py",
        ("*",),
        (
            "tests/detectors/oriented_anchor/test_detector_coding.py",
            "tests/detectors/oriented_anchor/test_detector_coding_range.py",
        ),
        ("tests/detectors/oriented_anchor/test_detector_coding.py",),
    ),
    Target(
        "record",
        "simgrasp/analysis/record.py",
        ("*",),
        (
            "tests/analysis/test_record.py",
            "tests/analysis/test_record_rows.py",
            "tests/analysis/test_record_messages.py",
        ),
        ("tests/analysis/test_record.py",),
    ),
    Target(
        "clutter",
        "simgrasp/bench/clutter.py",
        ("scene_ending", "failures_after"),
        ("tests/bench/test_scene_ending.py",),
        ("tests/bench/test_clutter_ending.py",),  # the simulated scenes: slow, ~20 s a mutant
    ),
)

#: What the report says about verdict-critical code it does not mutate, and why.
NOT_MUTATED = (
    "The clutter scene loop itself (`simgrasp/bench/clutter.py`, `_grasp_until_clear`) is "
    "not mutated, only its judgement (`scene_ending`, `failures_after`): every mutant of "
    "the loop costs real simulated scenes (about 20 s each on 2 cores); "
    "`tests/bench/test_clutter_ending.py` checks the rule in the loop by simulating.",
    "Module-level constants and dataclass defaults (`METRIC_JACCARD`, `CANDIDATE_SCORE`, "
    "`ExecutionConfig.success_lift_m`, ...) are not mutated by mutmut, which mutates "
    "function bodies; tests pin each threshold at both of its sides instead.",
)


@dataclass(frozen=True)
class Equivalent:
    """A rule naming surviving mutants that no test can kill, and why.

    Attributes:
        targets: ``fnmatch`` pattern of the targets it applies to.
        function: ``fnmatch`` pattern of the mutated function.
        removed, added: regular expressions that the mutant's removed and added lines (joined
            by newlines) match.
        reason: why the mutant behaves like the original for every input the code accepts.
    """

    targets: str
    function: str
    removed: str
    added: str
    reason: str

    def matches(self, target: str, function: str, diff: str) -> bool:
        removed = "\n".join(line[1:] for line in diff.splitlines() if line.startswith("-"))
        added = "\n".join(line[1:] for line in diff.splitlines() if line.startswith("+"))
        return (
            fnmatch.fnmatchcase(target, self.targets)
            and fnmatch.fnmatchcase(function, self.function)
            and re.search(self.removed, removed) is not None
            and re.search(self.added, added) is not None
        )


#: The equivalent mutants, by rule (each surviving mutant is checked against every rule).
EQUIVALENT = (
    Equivalent(
        "stats",
        "*",
        r"binomtest\((only_a|losses), discordant, 0\.5, alternative=",
        r"binomtest\((only_a|losses), discordant, (alternative=|0\.5, \)|0\.5,\s*\))",
        "scipy's binomtest defaults to p = 0.5 and a two-sided alternative: leaving out the "
        "default it states is the same call",
    ),
    Equivalent(
        "stats",
        "*",
        r"if (p1|baseline_rate) >= 0\.5 else",
        r"if (p1|baseline_rate) > 0\.5 else",
        "at a rate of exactly 0.5 both branches give the same value (0.5 - delta and "
        "0.5 + delta have the same variance p (1 - p); 1 - 0.5 is 0.5)",
    ),
    Equivalent(
        "stats",
        "paired_difference_interval",
        r"max\(\(b \+ c\) - \(b - c\) \*\* 2 / n, 0\.0\)",
        r"max\(\(b \+ c\) - \(b - c\) \*\* 2 / n, 1\.0\)",
        "with b, c >= 1/2 and b + c <= n - 1 the radicand is at least (3 n - 4) / n >= 1, so "
        "neither guard ever binds",
    ),
    Equivalent(
        "stats",
        "sign_test_power",
        r"np\.arange\(1, trials \+ 1\)",
        r"np\.arange\(trials \+ 1\)|np\.arange\(1, trials \+ 2\)",
        "a discordant count of 0 never rejects (its threshold, 1, has a tail of 0) and one of "
        "trials + 1 has probability 0, so neither adds to the power",
    ),
    Equivalent(
        "stats",
        "rejecting_losses",
        r"initial=0\)",
        r"initial=1\)",
        "the counts are >= 0, so max(d, 1) differs from max(d, 0) only when every count is 0 "
        "(or there is none), where the extra halving leaves the bracket [0, 1] as it is",
    ),
    Equivalent(
        "stats",
        "minimum_detectable_drop",
        r"\* step, 6\)",
        r"\* step, 7\)",
        "the drop is a whole number of steps of 0.25 points (4 decimals): rounding it to 6 or "
        "7 decimals gives the same float",
    ),
    Equivalent(
        "stats",
        "minimum_detectable_difference",
        r"xtol=1e-10,|_trials_needed\(baseline_rate, largest, alpha, power\) > trials",
        r"^\s*\)$|_trials_needed\(baseline_rate, largest, alpha, power\) >= trials",
        "brentq's tolerance only sets the root's precision (its default 2e-12 instead of "
        "1e-10; every caller prints it to 4 decimals), and the trials needed for the largest "
        "difference equal a whole trial count only on a set of measure zero",
    ),
    Equivalent(
        "rectangle",
        "_jaccard",
        r"np\.where\(union > 0, inter / np\.where\(union > 0, union, 1\.0\), 0\.0\)",
        r"np\.where\(union >= 0, |np\.where\(union >= 0, union, 1\.0\)|union, 2\.0\), 0\.0\)",
        "where the union is 0 the intersection is 0 too, so 0 / 1, 0 / 2 and the 0.0 branch "
        "are the same Jaccard 0",
    ),
    Equivalent(
        "rectangle",
        "*",
        r"np\.asarray\((a|width_m|theta_deg|rects), dtype=np\.float64\)",
        r"np\.asarray\((a|width_m|theta_deg|rects), (dtype=None)?\)",
        "the array meets a float64 operand (a division by 2.0, deg2rad, or the float64 "
        "arithmetic of the corners) before any value is kept, so the explicit dtype only "
        "states it",
    ),
    Equivalent(
        "rectangle",
        "*",
        r"np\.stack\(\[np\.sin\(t\), np\.cos\(t\)\], axis=-1\)",
        r"np\.stack\(\[np\.sin\(t\), np\.cos\(t\)\], axis=\+1\)",
        "t is one-dimensional, so its last axis is axis 1 of the stack",
    ),
    Equivalent(
        "rectangle",
        "*",
        r"\.reshape\(-1\)",
        r"\.reshape\(-2\)",
        "NumPy takes any negative size as the one unknown dimension",
    ),
    Equivalent(
        "regression",
        "judge",
        r"minimum_detectable_drop\(trials, flip_rate, alpha, POWER\)",
        r"minimum_detectable_drop\(trials, flip_rate, alpha, \)",
        "minimum_detectable_drop's power defaults to 0.8, which POWER is",
    ),
    Equivalent(
        "*",
        "*",
        r"\.reshape\(-1, ",
        r"\.reshape\(-2, ",
        "NumPy takes any negative size as the one unknown dimension: reshape(-2, 5) is "
        "reshape(-1, 5)",
    ),
    Equivalent(
        "coding",
        "xǁOffsetCoderǁ*",
        r"np\.asarray\((rects|anchors|offsets), dtype=np\.float64\)",
        r"np\.asarray\((rects|anchors|offsets), (dtype=None)?\)",
        "every use of this array meets a float64 operand first (the other array, or std), "
        "so NumPy promotes the result to float64 whatever the input's dtype",
    ),
    Equivalent(
        "rectangle",
        "[rwxi]*",  # wrap_angle_deg, rectangles_from_corners, intersection_area, rotated_*,
        # rectangle_metric, xǁGraspRectangleǁfrom_array
        r"np\.asarray\((angle_deg|corners|a|b|ground_truth|prediction|row), dtype=np\.float64\)",
        r"np\.asarray\((angle_deg|corners|a|b|ground_truth|prediction|row), (dtype=None)?\)",
        "the array's every use converts it to float64 first (rectangle_corners, "
        "angle_difference_deg, float(), or arithmetic with a float64 operand), so the "
        "explicit dtype only states it",
    ),
    Equivalent(
        "rectangle",
        "wrap_angle_deg",
        r"\+ 90\.0, 180\.0\)",
        r"- 90\.0, 180\.0\)",
        "a shift by -90 or +90 before taking the angle modulo 180 is the same shift",
    ),
    Equivalent(
        "rectangle",
        "_orientation",
        r"rects\[:, 2\] \* rects\[:, 3\] < 0\.0, -1\.0, 1\.0",
        r"rects\[:, 2\] (/ rects\[:, 3\] < 0\.0|\* rects\[:, 3\] <= 0\.0), -1\.0, 1\.0",
        "w / h and w h have the same sign, and differ from '< 0' only where a side is zero: "
        "such a rectangle has no area and intersection_area returns 0 for it before its "
        "orientation matters",
    ),
    Equivalent(
        "rectangle",
        "_orientation",
        r"< 0\.0, -1\.0, 1\.0\)",
        r"< 0\.0, (-2\.0, 1\.0|-1\.0, 2\.0)\)",
        "the orientation scales the inward normals: a clip half-plane n . (p - q) >= 0 and "
        "its crossing fraction side / (side - side_next) do not change with the normal's "
        "length",
    ),
    Equivalent(
        "rectangle",
        "_clip_half_plane",
        r"take_along_axis\(side, following, axis=-1\)|argsort\(~emitted_valid, axis=-1, ",
        r"take_along_axis\(side, following, \)|argsort\(~emitted_valid, kind",
        "axis=-1 is NumPy's default for take_along_axis and argsort",
    ),
    Equivalent(
        "rectangle",
        "*",
        r'kind="stable"',
        r'kind="STABLE"',
        "NumPy reads the sort kind case-insensitively",
    ),
    Equivalent(
        "rectangle",
        "_clip_half_plane",
        r"side - side_next, 1\.0\)",
        r"side - side_next, 2\.0\)",
        "the placeholder divisor only fills the pairs that do not cross, whose fraction is "
        "never used (their crossing point is not emitted)",
    ),
    Equivalent(
        "rectangle",
        "_clip_half_plane",
        r"k \+ 2\]|, k \+ 2\)",
        r"k \+ 3\]|, k \+ 3\)",
        "a convex polygon crosses a line at most twice, so at most k + 2 points are ever "
        "emitted: one more slot (or a higher cap) stays unused",
    ),
    Equivalent(
        "rectangle",
        "_polygon_area",
        r"np\.roll\(closed, -1, axis=-2\)",
        r"np\.roll\(closed, \+1, axis=-2\)",
        "pairing each vertex with the previous one instead of the next walks the polygon "
        "backwards: the shoelace sum changes sign, its absolute value does not",
    ),
    Equivalent(
        "rectangle",
        "_quad_intersection_area",
        r"origin = cb\.mean\(axis=-2, keepdims=True\)",
        r"origin = cb\.mean\((axis=None, )?keepdims=True\)",
        "the origin only translates both quads before clipping (for precision): any origin "
        "gives the same areas, up to rounding",
    ),
    Equivalent(
        "rectangle",
        "_quad_intersection_area",
        r"np\.roll\(corners_b, -1, axis=-2\) - corners_b",
        r"np\.roll\(corners_b, -1, axis=-2\) \+ corners_b",
        "with the origin at b's centre, p_j+1 + p_j is twice the midpoint of edge j, which "
        "points along that edge's outward normal; turned by 90 degrees it points along edge "
        "j, so each half-plane is bounded by the line of edge j-1 through p_j: the same four "
        "half-planes, in another order",
    ),
    Equivalent(
        "stats",
        "*",
        r"binomtest\((only_a|losses), discordant, 0\.5, alternative=",
        r"binomtest\((only_a|losses), discordant, (alternative=|0\.5, \).pvalue)",
        "scipy's binomtest defaults to p = 0.5 and alternative='two-sided'; only the "
        "one-sided test's alternative matters, and its mutants are killed",
    ),
    Equivalent(
        "stats",
        "_trials_needed",
        r"p1 >= 0\.5 else",
        r"p1 > 0\.5 else",
        "at p1 = 0.5 the alternatives 0.5 - delta and 0.5 + delta are symmetric: the same n",
    ),
    Equivalent(
        "stats",
        "minimum_detectable_difference",
        r"baseline_rate >= 0\.5 else 1\.0 - baseline_rate",
        r"baseline_rate > 0\.5 else 1\.0 - baseline_rate",
        "at a rate of 0.5 both branches give 0.5",
    ),
    Equivalent(
        "rectangle",
        "xǁDetectionsǁempty",
        r"np\.zeros\(\(0, 5\)\)",
        r"np\.zeros\(\(0, 6\)\)",
        "Detections reshapes its rectangles to (-1, 5): an empty (0, 6) array becomes (0, 5)",
    ),
)


def equivalent_reason(target: str, function: str, diff: str) -> str | None:
    """Why the mutant ``diff`` of ``function`` is equivalent, or None if no rule says so."""
    for rule in EQUIVALENT:
        if rule.matches(target, function, diff):
            return rule.reason
    return None


def source_sha256(target: Target) -> str:
    """The sha256 of the target's source file as it is now."""
    return hashlib.sha256((ROOT / target.source).read_bytes()).hexdigest()


def _module_name(target: Target) -> str:
    return target.source.removesuffix(".py").replace("/", ".")


def _mutant_function(name: str, target: Target) -> str:
    """``simgrasp.grasp.rectangle.x_wrap_angle_deg__mutmut_3`` -> ``wrap_angle_deg``."""
    local = name.removeprefix(_module_name(target) + ".")
    local = re.sub(r"__mutmut_\d+$", "", local)
    return local.removeprefix("x_") if local.startswith("x_") else local


def _selected(name: str, target: Target) -> bool:
    function = _mutant_function(name, target)
    return any(fnmatch.fnmatchcase(function, pattern) for pattern in target.functions)


def _copy_tree(work: Path) -> None:
    """The package, the tests and the shipped folders into ``work`` (fresh)."""
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    shutil.copytree(ROOT / "simgrasp", work / "simgrasp", ignore=ignore)
    shutil.copytree(ROOT / "tests", work / "tests", ignore=ignore)
    for name in SHIPPED:
        source = ROOT / name
        if source.is_dir():
            shutil.copytree(source, work / name, ignore=ignore)
        elif source.is_file():
            (work / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, work / name)


def _write_config(work: Path, target: Target, tests: tuple[str, ...]) -> None:
    """The repository's pyproject.toml with the target's ``[tool.mutmut]`` section, in ``work``."""
    shutil.copy2(ROOT / "pyproject.toml", work / "pyproject.toml")
    lines = [
        "",
        "[tool.mutmut]",
        'source_paths = ["simgrasp/"]',
        f'only_mutate = ["{target.source}"]',
        "also_copy = [" + ", ".join(f'"{p}/"' for p in SHIPPED[:4]) + ', "setup.py"]',
        "pytest_add_cli_args_test_selection = [" + ", ".join(f'"{t}"' for t in tests) + "]",
        'pytest_add_cli_args = ["-p", "no:cacheprovider", "-q"]',
        "use_git_change_detection = false",
        "",
    ]
    with (work / "pyproject.toml").open("a") as config:
        config.write("\n".join(lines))


def _globs(target: Target) -> list[str]:
    """mutmut's name patterns of the target's mutants."""
    module = _module_name(target)
    if target.functions == ("*",):
        return [f"{module}.*"]
    return [
        f"{module}.{p}__mutmut_*" if p.startswith("xǁ") else f"{module}.x_{p}__mutmut_*"
        for p in target.functions
    ]


def _exit_codes(work: Path, target: Target) -> dict[str, int | None]:
    meta = work / "mutants" / (target.source + ".meta")
    codes = json.loads(meta.read_text())["exit_code_by_key"]
    return {n: c for n, c in codes.items() if _selected(n, target)}


def _status(exit_code: int | None) -> str:
    """mutmut's status of an exit code (``mutmut.stats.status_by_exit_code``)."""
    from mutmut.stats import status_by_exit_code

    return str(status_by_exit_code[exit_code])


def _diff(work: Path, name: str) -> str:
    shown = subprocess.run(
        [sys.executable, "-m", "mutmut", "show", name],
        cwd=work,
        capture_output=True,
        text=True,
        check=False,  # mutmut show exits 1 after printing the diff
    )
    return "\n".join(
        line
        for line in shown.stdout.splitlines()
        if line.startswith(("+", "-")) and not line.startswith(("+++", "---"))
    )


def _work_dir(target: Target, before: bool) -> Path:
    return BUILD / (target.name + ("-before" if before else ""))


def _tests(target: Target, before: bool) -> tuple[str, ...]:
    tests = target.tests_before if before else target.tests
    return tuple(t for t in tests if (ROOT / t).is_file())


def _mutate(work: Path, names: list[str]) -> float:
    """Run mutmut on the mutants ``names`` (names or patterns) in ``work``; seconds taken."""
    started = time.monotonic()
    subprocess.run(
        [sys.executable, "-m", "mutmut", "run", "--max-children", "1", *names],
        cwd=work,
        check=False,
    )
    return time.monotonic() - started


def run_target(target: Target, before: bool) -> dict:
    """Mutate ``target`` in a fresh copy of the tree and judge every mutant; its record."""
    work = _work_dir(target, before)
    _copy_tree(work)
    _write_config(work, target, _tests(target, before))
    (work / "source.sha256").write_text(source_sha256(target))
    seconds = _mutate(work, _globs(target))
    (work / "seconds").write_text(f"{seconds:.1f}")
    return collect(target, before)


def rerun_survivors(target: Target) -> dict:
    """Judge the surviving mutants of the last run again with the current tests (the source
    must be unchanged); the others keep their verdicts."""
    work = _work_dir(target, False)
    if (work / "source.sha256").read_text() != source_sha256(target):
        raise SystemExit(f"{target.source} changed since its last run: run {target.name} in full")
    shutil.rmtree(work / "tests")
    shutil.copytree(ROOT / "tests", work / "tests", ignore=shutil.ignore_patterns("__pycache__"))
    _write_config(work, target, _tests(target, False))
    explained = {  # survivors the last report explains: an equivalent mutant stays one
        r["name"]
        for r in _load_report()["targets"].get(target.name, {}).get("after", {}).get("results", [])
        if r.get("equivalent") and r["name"] in _exit_codes(work, target)
    }
    survivors = [
        n
        for n, c in _exit_codes(work, target).items()
        if not _is_killed(_status(c)) and n not in explained
    ]
    if survivors:
        meta = work / "mutants" / (target.source + ".meta")
        earlier = json.loads(meta.read_text())["exit_code_by_key"]
        seconds = float((work / "seconds").read_text()) + _mutate(work, survivors)
        (work / "seconds").write_text(f"{seconds:.1f}")
        # mutmut forgets the verdicts of the mutants it did not run: keep the earlier ones
        record = json.loads(meta.read_text())
        codes = record["exit_code_by_key"]
        codes.update({n: c for n, c in earlier.items() if n not in survivors})
        meta.write_text(json.dumps(record))
    return collect(target, False)


def _is_killed(status: str) -> bool:
    return status in ("killed", "timeout", "segfault")


def collect(target: Target, before: bool) -> dict:
    """The record of a target's last run in its work folder."""
    work = _work_dir(target, before)
    statuses = {n: _status(c) for n, c in _exit_codes(work, target).items()}
    mutants = []
    for name in sorted(statuses, key=lambda n: (_mutant_function(n, target), len(n), n)):
        status = statuses[name]
        record = {"name": name, "function": _mutant_function(name, target), "status": status}
        if not _is_killed(status):
            diff = _diff(work, name)
            record["diff"] = diff
            record["equivalent"] = equivalent_reason(target.name, record["function"], diff)
        mutants.append(record)
    killed = sum(_is_killed(m["status"]) for m in mutants)
    explained = sum(bool(m.get("equivalent")) for m in mutants)
    considered = len(mutants) - explained
    return {
        "target": target.name,
        "source": target.source,
        "source_sha256": (work / "source.sha256").read_text(),
        "functions": list(target.functions),
        "tests": list(_tests(target, before)),
        "mutants": len(mutants),
        "killed": killed,
        "equivalent": explained,
        "score": round(killed / considered, 4) if considered else 1.0,
        "seconds": float((work / "seconds").read_text()),
        "results": mutants,
    }


def _load_report() -> dict:
    if REPORT_JSON.is_file():
        return json.loads(REPORT_JSON.read_text())
    return {"command": "scripts/mutation.sh", "targets": {}}


def markdown(report: dict) -> str:
    """The text of ``report.md`` from ``report.json``: the scores, then every survivor."""
    lines = [
        "# Mutation testing of the verdict-critical modules",
        "",
        "Written by `scripts/mutation.sh` (mutmut "
        f"{report.get('mutmut', '?')}); every figure below is in `report.json`. Each target's",
        "mutants are judged by the target's own test files only. Score = killed / (mutants -",
        "equivalent); `before` uses the test files as they were before issue 34. `current`:",
        "whether the source's sha256 when this report was written is the one its score was",
        "measured on (a target measured before its module changed says `stale`).",
        "",
        "| target | source | functions | mutants | killed before | score before | killed | "
        "equivalent | score | current | run [s] |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    by_name = {t.name: t for t in TARGETS}
    for name, entry in report["targets"].items():
        now, before = entry.get("after"), entry.get("before")
        if now is None:
            continue
        killed_before = str(before["killed"]) if before else "n/a"
        score_before = f"{100 * before['score']:.1f} %" if before else "n/a"
        current = name in by_name and now["source_sha256"] == source_sha256(by_name[name])
        lines.append(
            f"| {name} | `{now['source']}` | {', '.join(now['functions'])} | {now['mutants']} | "
            f"{killed_before} | {score_before} | {now['killed']} | "
            f"{now['equivalent']} | {100 * now['score']:.1f} % | "
            f"{'yes' if current else 'stale'} | {now['seconds']:.0f} |"
        )
    missing = [t.name for t in TARGETS if "after" not in report["targets"].get(t.name, {})]
    if missing:
        lines += ["", f"Not measured yet: {', '.join(missing)} (`scripts/mutation.sh NAME`)."]
    lines += ["", "## Not mutated", ""] + [f"- {note}" for note in NOT_MUTATED]
    lines += ["", "## Surviving mutants", ""]
    for name, entry in report["targets"].items():
        now = entry.get("after")
        if now is None:
            continue
        survivors = [m for m in now["results"] if "diff" in m]
        lines.append(f"### {name} ({len(survivors)} surviving)")
        lines.append("")
        for mutant in survivors:
            reason = mutant.get("equivalent") or "**open**: no test kills it yet"
            lines.append(f"- `{mutant['name']}` ({mutant['status']}): {reason}")
            lines.append("")
            lines.append("  ```diff")
            lines += [f"  {line}" for line in mutant["diff"].splitlines()]
            lines.append("  ```")
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("targets", nargs="*", help=f"default: all of {[t.name for t in TARGETS]}")
    parser.add_argument("--before", action="store_true", help="also score the tests before")
    parser.add_argument(
        "--survivors",
        action="store_true",
        help="judge only the last run's survivors again, with the current tests",
    )
    parser.add_argument(
        "--collect", action="store_true", help="rewrite the report from the last runs only"
    )
    parser.add_argument(
        "--only-before", action="store_true", help="score the tests before issue 34 only"
    )
    args = parser.parse_args(argv)
    by_name = {t.name: t for t in TARGETS}
    unknown = sorted(set(args.targets) - set(by_name))
    if unknown:
        parser.error(f"unknown targets {unknown}; valid: {', '.join(by_name)}")
    chosen = [by_name[n] for n in args.targets] or list(TARGETS)
    from importlib.metadata import version

    REPORT_DIR.mkdir(parents=True, exist_ok=True)
    report = _load_report()
    report["mutmut"] = version("mutmut")
    for target in chosen:
        entry = report["targets"].setdefault(target.name, {})
        if args.collect:
            if _work_dir(target, True).is_dir():
                entry["before"] = collect(target, before=True)
            entry["after"] = collect(target, before=False)
        elif args.survivors:
            entry["after"] = rerun_survivors(target)
        elif args.only_before:
            entry["before"] = run_target(target, before=True)
        else:
            if args.before:
                entry["before"] = run_target(target, before=True)
            entry["after"] = run_target(target, before=False)
        report["targets"] = {t.name: report["targets"][t.name] for t in TARGETS
                             if t.name in report["targets"]}  # fmt: skip
        REPORT_JSON.write_text(json.dumps(report, indent=1, ensure_ascii=False) + "\n")
        REPORT_MD.write_text(markdown(report))
        for stage, done in entry.items():
            print(f"{target.name} {stage}: {done['killed']} / {done['mutants']} killed, "
                  f"score {100 * done['score']:.1f} %", flush=True)  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
