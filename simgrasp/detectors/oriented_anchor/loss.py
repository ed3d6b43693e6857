"""The detection loss (paper, Section III.D) with hard negative mining.

``L = (L_cls + alpha * L_reg) / (4 P)``: ``L_reg`` sums smooth-L1 (beta = 1) over the 5
standardised offsets of the ``P`` positive anchors; ``L_cls`` sums the cross-entropy of the
positives (class graspable) and of the mined negatives (class ungraspable). Mining is per
image (as in SSD): an image with ``P_i`` positives contributes its ``3 P_i`` negatives of
highest graspable confidence, or all its negatives when it has fewer (``eligible`` narrows
the anchors mined from: :mod:`simgrasp.detectors.oriented_anchor.unlabelled`). ``P`` is the batch's
total. With no positive in the batch there is nothing to learn from: the loss is 0 (finite,
with a graph, so ``backward()`` still works).

Class channels: index 0 = ungraspable, index 1 = graspable.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
import torch.nn.functional as F

#: Index of the graspable class in the classification output.
GRASPABLE = 1


@dataclass(frozen=True)
class LossTerms:
    """One batch's loss: ``total`` (a tensor to back-propagate) and its parts as numbers."""

    total: torch.Tensor
    classification: float
    regression: float
    positives: int
    negatives: int


def hard_negative_mask(
    cls_logits: torch.Tensor,
    positive: torch.Tensor,
    ratio: int = 3,
    eligible: torch.Tensor | None = None,
) -> torch.Tensor:
    """``(B, A) bool``: per image, the ``ratio * P_i`` negatives most confidently graspable.

    Args:
        cls_logits: ``(B, A, 2)`` class logits.
        positive: ``(B, A) bool``.
        ratio: negatives per positive.
        eligible: ``(B, A) bool``, the anchors that may be negatives; None: every anchor
            not positive (the paper's).
    """
    candidate = ~positive if eligible is None else eligible & ~positive
    with torch.no_grad():
        # log p_graspable - log p_ungraspable ranks anchors like the graspable probability.
        margin = cls_logits[..., GRASPABLE] - cls_logits[..., 1 - GRASPABLE]
        margin = margin.masked_fill(~candidate, float("-inf"))
        rank = margin.argsort(dim=1, descending=True).argsort(dim=1)  # (B, A), 0 = hardest
        num_negatives = candidate.sum(dim=1, keepdim=True)
        quota = torch.minimum(ratio * positive.sum(dim=1, keepdim=True), num_negatives)
        return (rank < quota) & candidate


def detection_loss(
    cls_logits: torch.Tensor,
    offsets: torch.Tensor,
    positive: torch.Tensor,
    target_offsets: torch.Tensor,
    alpha: float = 2.0,
    negative_ratio: int = 3,
    eligible: torch.Tensor | None = None,
) -> LossTerms:
    """The paper's loss for one batch.

    Args:
        cls_logits: ``(B, A, 2)``.
        offsets: ``(B, A, 5)`` predicted standardised offsets.
        positive: ``(B, A) bool`` from a matcher.
        target_offsets: ``(B, A, 5)`` encoded ground truth (only positives are read).
        alpha: weight of the regression term.
        negative_ratio: mined negatives per positive.
        eligible: ``(B, A) bool`` anchors the negatives are mined from (None: all).
    """
    negative = hard_negative_mask(cls_logits, positive, negative_ratio, eligible)
    num_pos = int(positive.sum())
    labels = positive.long()
    chosen = positive | negative
    l_cls = F.cross_entropy(cls_logits[chosen], labels[chosen], reduction="sum")
    l_reg = F.smooth_l1_loss(offsets[positive], target_offsets[positive], reduction="sum")
    total = (l_cls + alpha * l_reg) / max(4 * num_pos, 1)
    return LossTerms(
        total, float(l_cls.detach()), float(l_reg.detach()), num_pos, int(negative.sum())
    )
