"""Hard negative mining counts and the loss against a hand computation."""

import numpy as np
import torch
import torch.nn.functional as F

from simgrasp.detectors.oriented_anchor.loss import detection_loss, hard_negative_mask


def test_hard_negatives_are_3p_per_image_or_all_when_fewer():
    torch.manual_seed(0)
    logits = torch.randn(4, 20, 2)
    positive = torch.zeros(4, 20, dtype=torch.bool)
    positive[0, :2] = True  # P = 2 -> 6 negatives
    positive[1, :7] = True  # P = 7 -> 21 > 13 negatives left -> all 13
    positive[3, 5] = True  # P = 1 -> 3; image 2 has no positive -> none
    mask = hard_negative_mask(logits, positive, ratio=3)
    assert mask.sum(dim=1).tolist() == [6, 13, 0, 3]
    assert not (mask & positive).any()
    # The chosen ones are the negatives most confidently graspable.
    p_graspable = torch.softmax(logits, dim=-1)[..., 1]
    for b, count in enumerate([6, 13, 0, 3]):
        negatives = np.flatnonzero(~positive[b].numpy())
        top = negatives[np.argsort(-p_graspable[b].numpy()[negatives])[:count]]
        assert set(np.flatnonzero(mask[b].numpy())) == set(top)


def test_loss_matches_the_formula():
    torch.manual_seed(1)
    logits = torch.randn(2, 12, 2, requires_grad=True)
    offsets = torch.randn(2, 12, 5, requires_grad=True)
    targets = torch.randn(2, 12, 5)
    positive = torch.zeros(2, 12, dtype=torch.bool)
    positive[0, [1, 4]] = True
    positive[1, 7] = True
    terms = detection_loss(logits, offsets, positive, targets, alpha=2.0)
    negative = hard_negative_mask(logits, positive)
    ce = -F.log_softmax(logits, dim=-1)
    l_cls = ce[..., 1][positive].sum() + ce[..., 0][negative].sum()
    diff = (offsets - targets)[positive].abs()
    l_reg = torch.where(diff < 1, 0.5 * diff**2, diff - 0.5).sum()
    assert terms.positives == 3 and terms.negatives == 9
    torch.testing.assert_close(terms.total, (l_cls + 2.0 * l_reg) / 12)
    terms.total.backward()
    assert torch.isfinite(logits.grad).all()


def test_loss_is_finite_with_zero_positives():
    logits = torch.randn(3, 50, 2, requires_grad=True)
    offsets = torch.randn(3, 50, 5, requires_grad=True)
    positive = torch.zeros(3, 50, dtype=torch.bool)
    terms = detection_loss(logits, offsets, positive, torch.zeros(3, 50, 5))
    assert torch.isfinite(terms.total) and terms.total.item() == 0.0
    terms.total.backward()
    assert torch.isfinite(offsets.grad).all()
