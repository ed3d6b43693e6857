"""Running the benchmark: one trial (:mod:`.trial`), many trials with the one error boundary
(:mod:`.runner`), the run folder as a record (:mod:`.run_folder`), and the endurance
benchmark (:mod:`.endurance`)."""

from simgrasp.bench.run_folder import FolderMode, open_run_folder
from simgrasp.bench.runner import Progress, RunOrigin, TrialSpec, run_benchmark, trial_list
from simgrasp.bench.trial import ObjectSession, TrialConfig, run_trial, trial_seed

__all__ = [
    "FolderMode",
    "ObjectSession",
    "Progress",
    "RunOrigin",
    "TrialConfig",
    "TrialSpec",
    "open_run_folder",
    "run_benchmark",
    "run_trial",
    "trial_list",
    "trial_seed",
]
