"""The held-out splits of a simulated dataset's images finished so far, by the rule its
``generation.json`` will use once complete (:func:`simgrasp.datagen.sim_dataset.held_out_splits`),
plus ``single_train_images``: the training images that show one object.

    python scripts/results/clutter_pilot/splits.py data/sim_clutter 10000 \
        results/clutter_pilot/splits.json
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from simgrasp.data.splits import OBJECT_SEPARATOR
from simgrasp.datagen import sim_dataset


def main(dataset_dir: str, listed: str, out: str) -> None:
    root = Path(dataset_dir).resolve()
    settings = json.loads((root / sim_dataset.GENERATION_FILE).read_text())["settings"]
    config = sim_dataset.dataset_config({"settings": settings})
    seed = int(settings["seed"])
    library = sim_dataset.open_library(root, seed, config, 1, print)
    names = library.names()
    done = [i for i in range(int(listed)) if sim_dataset.image_done(root / "images", i)]
    objects = {i: sim_dataset.image_object(seed, i, names, config) for i in done}
    splits = sim_dataset.held_out_splits(library, objects, sim_dataset.SplitConfig())
    splits["single_train_images"] = [
        i for i in splits["train_images"] if OBJECT_SEPARATOR not in objects[i]
    ]
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    Path(out).write_text(json.dumps({"images_done": len(done), "splits": splits}) + "\n")
    print({k: len(v) for k, v in splits.items() if isinstance(v, list)})


if __name__ == "__main__":
    main(*sys.argv[1:])
