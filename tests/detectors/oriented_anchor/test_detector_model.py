"""Backbone registry, head output layout, and pretrained weights from a file."""

import pytest
import torch
import torchvision.models as tvm

from simgrasp.detectors.oriented_anchor.backbones import BACKBONES, build_backbone
from simgrasp.detectors.oriented_anchor.config import DetectorConfig
from simgrasp.detectors.oriented_anchor.model import GraspNet
from simgrasp.errors import UserError


@pytest.mark.parametrize("name", list(BACKBONES))
@pytest.mark.parametrize("feature, stride", [("c4", 16), ("c5", 32)])
def test_backbone_strides_and_channels(name, feature, stride):
    trunk = build_backbone(name, feature).eval()
    with torch.inference_mode():
        out = trunk(torch.zeros(1, 3, 64, 96))
    assert tuple(out.shape) == (1, BACKBONES[name].channels[feature], 64 // stride, 96 // stride)


def test_unknown_backbone_lists_the_valid_ones():
    with pytest.raises(UserError, match="valid backbones: .*resnet50.*mobilenet_v3_small"):
        DetectorConfig(backbone="resnet9000")
    with pytest.raises(UserError, match="valid features: c4, c5"):
        DetectorConfig(feature="c3")
    with pytest.raises(UserError, match="valid modes: rgb, rgd"):
        DetectorConfig(input_mode="rgbd")


def test_head_layout_follows_the_anchor_order():
    config = DetectorConfig(k=4)
    net = GraspNet(config).eval()
    with torch.no_grad():
        for head, per in ((net.classifier, 2), (net.regressor, 5)):
            head.weight.zero_()
            # channel a * per + m carries the value 10 a + m
            head.bias.copy_(torch.tensor([10.0 * a + m for a in range(4) for m in range(per)]))
        cls_logits, offsets = net(torch.zeros(2, 3, 64, 64))
    assert cls_logits.shape == (2, 4 * 4 * 4, 2) and offsets.shape == (2, 64, 5)
    anchor = torch.arange(64)
    expected = 10.0 * (anchor % 4)[:, None] + torch.arange(5)[None]
    torch.testing.assert_close(offsets[1], expected)
    torch.testing.assert_close(cls_logits[0], expected[:, :2])


def test_pretrained_state_dict_is_loaded(tmp_path):
    reference = tvm.resnet18()
    path = tmp_path / "resnet18.pth"
    torch.save(reference.state_dict(), path)
    trunk = build_backbone("resnet18", "c4", path)
    torch.testing.assert_close(trunk[0].weight, reference.conv1.weight)
    torch.save({"not": torch.zeros(1)}, path)
    with pytest.raises(UserError, match="not a torchvision resnet18 state dict"):
        build_backbone("resnet18", "c4", path)
    path.write_bytes(b"garbage")
    with pytest.raises(UserError, match="cannot read pretrained weights"):
        build_backbone("resnet18", "c4", path)
    with pytest.raises(UserError, match="not found"):
        build_backbone("resnet18", "c4", tmp_path / "missing.pth")
