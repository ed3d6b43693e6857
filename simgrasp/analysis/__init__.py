"""What runs mean: summaries and the paper's table from trial rows (:mod:`.report`),
comparisons of policies (:mod:`.compare`), the regression verdict (:mod:`.regression`),
intervals and tests (:mod:`.stats`), plots (:mod:`.plots`) and trial pictures
(:mod:`.media`), the row schema (:mod:`.record`) and a reader for notebooks
(:mod:`.run_reader`). Everything here is a function of rows already written."""

from simgrasp.analysis.compare import compare_runs, format_comparison
from simgrasp.analysis.record import TrialRecord
from simgrasp.analysis.regression import judge
from simgrasp.analysis.report import format_overview, format_table, read_trials, summarize
from simgrasp.analysis.run_reader import RunResults, read_run
from simgrasp.analysis.stats import mcnemar_exact, wilson_interval

__all__ = [
    "RunResults",
    "TrialRecord",
    "compare_runs",
    "format_comparison",
    "format_overview",
    "format_table",
    "judge",
    "mcnemar_exact",
    "read_run",
    "read_trials",
    "summarize",
    "wilson_interval",
]
