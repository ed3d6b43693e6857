"""Accuracy tables recomputed from rows agree with the rectangle metric."""

import numpy as np
import pytest

from simgrasp.detectors.common.evaluation import (
    accuracy,
    evaluation_row,
    format_tables,
    mean_tables,
    paper_tables,
)
from simgrasp.grasp.rectangle import rectangle_metric


def _rows(seed=0, n=40):
    rng = np.random.default_rng(seed)
    rows, cases = [], []
    for i in range(n):
        gts = np.column_stack(
            [rng.uniform(40, 60, (3, 2)), rng.uniform(20, 40, (3, 2)), rng.uniform(-90, 90, 3)]
        )
        prediction = np.array(
            [*rng.uniform(40, 60, 2), *rng.uniform(20, 40, 2), rng.uniform(-90, 90)]
        )
        rows.append(evaluation_row(i, prediction, 0.9, gts))
        cases.append((prediction, gts))
    return rows, cases


def test_accuracy_equals_the_rectangle_metric():
    rows, cases = _rows()
    for angle, jaccard in ((30.0, 0.25), (10.0, 0.25), (30.0, 0.35), (20.0, 0.1)):
        expected = np.mean([rectangle_metric(p, g, angle, jaccard) for p, g in cases])
        assert 0 < expected < 1
        assert accuracy(rows, angle, jaccard) == pytest.approx(expected)


def test_paper_tables_and_their_mean():
    rows, _ = _rows()
    tables = paper_tables(rows)
    assert list(tables["jaccard"]) == ["0.20", "0.25", "0.30", "0.35"]
    assert list(tables["angle"]) == ["10", "15", "20", "25", "30"]
    assert tables["jaccard"]["0.25"] == tables["angle"]["30"] == accuracy(rows)
    values = list(tables["jaccard"].values())
    assert values == sorted(values, reverse=True)  # stricter thresholds, lower accuracy
    other = paper_tables(_rows(1)[0])
    mean = mean_tables([tables, other])
    assert mean["angle"]["20"] == pytest.approx((tables["angle"]["20"] + other["angle"]["20"]) / 2)
    text = format_tables({"fold 0": tables, "mean": mean})
    assert "Table III" in text and "Table IV" in text and "mean" in text


def test_an_image_without_a_positive_label_is_left_out_of_the_accuracy():
    """Its top-1 can be neither right nor wrong: the accuracy is that of the labelled rows,
    and unscored() counts the rest."""
    from simgrasp.detectors.common.evaluation import unscored

    rows, cases = _rows()
    unlabelled = [evaluation_row(100 + i, cases[i][0], 0.9, np.zeros((0, 5))) for i in range(7)]
    assert unscored(rows) == 0 and unscored(rows + unlabelled) == 7
    expected = np.mean([rectangle_metric(p, g, 30.0, 0.25) for p, g in cases])
    assert accuracy(rows + unlabelled) == pytest.approx(expected)
    assert np.isnan(accuracy(unlabelled))


def test_a_row_read_back_from_its_json_line_is_the_same_row():
    import json

    from simgrasp.detectors.common.evaluation import EvaluationRow

    for row in _rows(2, 5)[0]:
        assert EvaluationRow.from_dict(json.loads(json.dumps(row.to_dict()))) == row
