"""``simgrasp ggcnn train|eval``: the documented commands run; bad input is one line on stderr
and exit code 2."""

import json

import numpy as np
import pytest

from simgrasp.cli.main import main as simgrasp_main
from simgrasp.data import write_bar_dataset


def main(argv):
    """``simgrasp ggcnn ARGV...``."""
    return simgrasp_main(["ggcnn", *argv])


@pytest.fixture()
def bars(tmp_path):
    """Four bar images in ``DIR/images`` with a ``DIR/generation.json`` holding splits."""
    dataset = write_bar_dataset(tmp_path / "images", 4, np.random.default_rng(0))
    ids = list(dataset.image_ids)
    splits = {"train_images": ids[:2], "image_test_images": ids[2:3], "object_test_images": ids[3:]}
    (tmp_path / "generation.json").write_text(json.dumps({"splits": splits}))
    return tmp_path


def test_train_then_eval_on_each_split(bars, capsys):
    images, model = bars / "images", bars / "ggcnn.pt"
    spec = f"{bars / 'generation.json'}:splits.train_images"
    assert (
        main(
            ["train", "--data", str(images), "--out", str(model), "--epochs", "1", "--images", spec]
        )
        == 0
    )
    (row,) = [json.loads(line) for line in (bars / "ggcnn.log.jsonl").read_text().splitlines()]
    assert row["epoch"] == 1 and row["images"] == 2 and row["step"] == 1
    for split in ("image", "object"):
        out = bars / f"eval_{split}.json"
        args = ["eval", "--data", str(images), "--checkpoint", str(model), "--split", split]
        assert main([*args, "--json", str(out)]) == 0
        result = json.loads(out.read_text())
        assert result["images"] == 1 and result["images_trained_on"] == 0
        assert set(result["tables"]) == {"jaccard", "angle"}
        assert result["images_spec"].endswith(f"splits.{split}_test_images")
    assert main(["eval", "--data", str(images), "--checkpoint", str(model), "--images", spec]) == 0
    assert "warning: 2 of these images were trained on" in capsys.readouterr().err


def _one_line_error(capsys, argv, match):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and match in err, err


def test_bad_input_is_one_line_and_exit_code_2(bars, tmp_path, capsys):
    images = str(bars / "images")
    missing = str(tmp_path / "missing.pt")
    _one_line_error(
        capsys, ["eval", "--data", images, "--checkpoint", missing], "no checkpoint file at"
    )
    lonely = write_bar_dataset(tmp_path / "lonely" / "imgs", 1, np.random.default_rng(0))
    _one_line_error(
        capsys,
        ["eval", "--data", str(lonely.root), "--checkpoint", missing, "--split", "image"],
        "--split image needs the dataset's generation.json",
    )
    _one_line_error(
        capsys,
        ["eval", "--data", images, "--checkpoint", missing, "--split", "image", "--images", "x"],
        "give --split or --images, not both",
    )
    _one_line_error(
        capsys,
        ["train", "--data", str(tmp_path / "nowhere"), "--out", str(tmp_path / "m.pt")],
        "dataset folder",
    )
    with pytest.raises(SystemExit) as stop:
        main(["eval", "--data", images, "--checkpoint", missing, "--split", "diagonal"])
    assert stop.value.code == 2
    assert capsys.readouterr().err.count("\n") == 1
