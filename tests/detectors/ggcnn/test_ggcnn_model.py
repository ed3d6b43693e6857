"""The GG-CNN network: the paper's layers and parameter count, maps of the input's size."""

import importlib

import numpy as np
import pytest
import torch
from torch import nn

import simgrasp.detectors.ggcnn
from simgrasp.detectors.ggcnn import GGCNN, GGCNNConfig
from simgrasp.errors import UserError


def test_every_public_name_imports():
    names = simgrasp.detectors.ggcnn.__all__
    assert names and len(set(names)) == len(names)
    module = importlib.import_module("simgrasp.detectors.ggcnn")
    assert all(getattr(module, name) is not None for name in names)


def test_the_layers_and_parameter_count_are_the_papers():
    model = GGCNN(GGCNNConfig())
    convs = [m for m in model.modules() if isinstance(m, (nn.Conv2d, nn.ConvTranspose2d))]
    layout = [(type(m).__name__, m.out_channels, m.kernel_size[0], m.stride[0]) for m in convs]
    assert layout == [
        ("Conv2d", 32, 9, 3),
        ("Conv2d", 16, 5, 2),
        ("Conv2d", 8, 3, 2),
        ("ConvTranspose2d", 8, 3, 2),
        ("ConvTranspose2d", 16, 5, 2),
        ("ConvTranspose2d", 32, 9, 3),
        ("Conv2d", 4, 2, 1),  # the four 2x2 heads as one 4-channel convolution
    ]
    # 1*32*81+32 + 32*16*25+16 + 16*8*9+8 + 8*8*9+8 + 8*16*25+16 + 16*32*81+32 + 32*4*4+4
    assert sum(p.numel() for p in model.parameters()) == 62_420
    assert sum(p.numel() for p in GGCNN(GGCNNConfig(input_mode="rgd")).parameters()) == 67_604


@pytest.mark.parametrize("height, width", [(300, 300), (320, 320), (37, 50)])
def test_the_maps_have_the_input_size(height, width):
    model = GGCNN(GGCNNConfig())
    with torch.inference_mode():
        maps = model(torch.zeros(2, 1, height, width))
    assert maps.shape == (2, 4, height, width) and torch.isfinite(maps).all()


def test_the_input_is_read_from_the_detector_input():
    image = np.arange(2 * 3 * 4 * 3, dtype=np.uint8).reshape(2, 3, 4, 3)
    np.testing.assert_array_equal(GGCNNConfig().select_channels(image), image[..., 2:3])
    assert GGCNNConfig().detector_input_mode == "rgd"  # depth = RGD's blue channel
    assert GGCNNConfig(input_mode="rgb").select_channels(image).shape == (2, 3, 4, 3)
    with pytest.raises(UserError, match="valid modes: depth, rgb, rgd"):
        GGCNNConfig(input_mode="grey")
    with pytest.raises(UserError, match="unknown GG-CNN settings"):
        GGCNNConfig.from_dict({"k": 4})
