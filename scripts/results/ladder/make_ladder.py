"""A ladder of detector checkpoints of known order: the shipped weights plus Gaussian noise
of growing size along one fixed random direction.

Rung ``s`` adds ``s * std(W) * E`` to every convolution and linear weight tensor ``W`` of
``policies/default.pt`` (``E``: one standard-normal draw per tensor from a generator seeded
by ``--seed``, the same for every rung), so a bigger ``s`` moves the weights further along
one line away from the trained ones; batch-norm statistics and biases stay as trained. The
files are byte-for-byte reproducible on CPU: ``ladder.json`` lists each rung's sha256.

    python scripts/results/ladder/make_ladder.py --out runs/ladder
"""

from __future__ import annotations

import argparse
import hashlib
import json
from pathlib import Path

import torch

from simgrasp.detectors.oriented_anchor.checkpoint import (
    Checkpoint,
    load_checkpoint,
    save_checkpoint,
)

#: Noise sizes (fractions of each tensor's standard deviation): the first is meant to be
#: equivalent to the shipped weights, the others to fall by roughly 5 points each.
RUNGS = (0.002, 0.07, 0.10, 0.13, 0.16)


def perturbed(checkpoint: Checkpoint, scale: float, seed: int) -> Checkpoint:
    """``checkpoint`` with ``scale * std(W) * E`` added to each weight tensor of two or more
    dimensions (``E`` drawn in the state dict's order from ``torch.Generator(seed)``)."""
    generator = torch.Generator().manual_seed(seed)
    state = {}
    for name, tensor in checkpoint.model_state.items():
        if tensor.is_floating_point() and tensor.ndim >= 2 and name.endswith("weight"):
            direction = torch.randn(tensor.shape, generator=generator, dtype=torch.float32)
            tensor = (tensor.float() + scale * tensor.float().std() * direction).to(tensor.dtype)
        state[name] = tensor
    ladder = {"source_sha256": checkpoint.metadata.get("sha256"), "noise": scale, "seed": seed}
    return Checkpoint(checkpoint.config, state, checkpoint.metadata | {"ladder": ladder}, None)


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--source", type=Path, default=Path("policies/default.pt"))
    parser.add_argument("--out", type=Path, default=Path("runs/ladder"))
    parser.add_argument("--seed", type=int, default=0, help="the noise direction's seed")
    parser.add_argument("--rungs", type=float, nargs="+", default=list(RUNGS))
    args = parser.parse_args()
    source = load_checkpoint(args.source)
    rungs = []
    for scale in args.rungs:
        path = args.out / f"noise-{scale:g}.pt"
        save_checkpoint(path, perturbed(source, scale, args.seed))
        rungs.append({"file": path.name, "noise": scale, "sha256": sha256(path)})
        print(f"{path}  noise {scale:g}  sha256 {rungs[-1]['sha256'][:12]}")
    record = {
        "source": str(args.source),
        "source_sha256": sha256(args.source),
        "seed": args.seed,
        "rungs": rungs,
    }
    (args.out / "ladder.json").write_text(json.dumps(record, indent=2) + "\n")


if __name__ == "__main__":
    main()
