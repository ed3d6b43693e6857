"""Compare the committed 240-trial runs with their re-runs on another CPU, trial by trial.

python scripts/results/reproducibility/compare_reruns.py > results/reproducibility/compare_reruns.txt

The runs it reads left the tree after 673a4d1: ``git show 673a4d1:results/pca-all-10/trials.jsonl``.
"""

from pathlib import Path

from simgrasp.analysis import read_trials

RESULTS = Path(__file__).resolve().parents[3] / "results"
PAIRS = {"oracle": "oracle-all-10", "pca": "pca-all-10", "default": "default-all-10"}


def _outcome_free(record) -> dict:
    return {k: v for k, v in record.to_json().items() if k not in ("timings", "policy")}


for name, committed in PAIRS.items():
    before = {r.key: r for r in read_trials(RESULTS / committed)}
    after = {r.key: r for r in read_trials(RESULTS / "rerun-amd-epyc" / name)}
    assert before.keys() == after.keys()
    same_outcome = sum(before[k].success == after[k].success for k in before)
    same_row = sum(_outcome_free(before[k]) == _outcome_free(after[k]) for k in before)
    print(
        f"{name:8s} trials {len(before)}  same outcome {same_outcome}  bit-identical rows "
        f"{same_row}  successes committed {sum(r.success for r in before.values())}, "
        f"re-run {sum(r.success for r in after.values())}"
    )
