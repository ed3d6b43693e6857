"""Feature extractors from torchvision, cut at C4 (stride 16) or C5 (stride 32).

A registry: each backbone registers a builder of the full torchvision model (random
weights; nothing is downloaded) and how to cut it. The CLI's choices and the error for an
unknown name come from :data:`BACKBONES`.

Cuts: ResNets end C4 after ``layer3`` and C5 after ``layer4``. VGG16's conv4/conv5 blocks
are taken *with* their max-pool (``features[:24]`` / ``features[:31]``) so the strides are 16
and 32 as the paper states. MobileNetV3 C4 ends with the last stride-16 block
(``features[:9]`` small, ``features[:13]`` large) and C5 with the final 1x1 conv.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import cast

import torch
import torchvision.models as tvm
from torch import nn

from simgrasp.detectors.common.safe_load import UnsafeFileError, load_tensors
from simgrasp.errors import UserError
from simgrasp.registry import Registry

#: Feature levels and their strides [px].
FEATURE_STRIDES = {"c4": 16, "c5": 32}

#: The light backbone used by default on the CPU (chosen by measurement, see the README).
LIGHT_BACKBONE = "mobilenet_v3_small"


@dataclass(frozen=True)
class BackboneSpec:
    """How to build one backbone.

    Attributes:
        name: registry name.
        build: returns the full torchvision model with random weights.
        cut: ``(model, feature) -> nn.Module`` mapping ``(B, 3, H, W)`` to features.
        channels: output channels per feature level.
    """

    name: str
    build: Callable[[], nn.Module]
    cut: Callable[[nn.Module, str], nn.Module]
    channels: dict[str, int]


BACKBONES: Registry[BackboneSpec] = Registry("backbone")


def _register(name: str, build: Callable[[], nn.Module], cut, channels: dict[str, int]) -> None:
    BACKBONES.register(name, BackboneSpec(name, build, cut, channels))


def _cut_resnet(model: nn.Module, feature: str) -> nn.Module:
    # torch types nn.Module attribute access as ``Tensor | Module``; these are submodules.
    names = ["conv1", "bn1", "relu", "maxpool", "layer1", "layer2"]
    names += ["layer3"] if feature == "c4" else ["layer3", "layer4"]
    return nn.Sequential(*(cast(nn.Module, getattr(model, name)) for name in names))


def _slicer(c4_end: int, c5_end: int) -> Callable[[nn.Module, str], nn.Module]:
    def cut(model: nn.Module, feature: str) -> nn.Module:
        # torch types nn.Module attribute access as ``Tensor | Module``; ``features`` of
        # VGG and MobileNetV3 is an nn.Sequential.
        features = cast(nn.Sequential, model.features)
        return features[: c4_end if feature == "c4" else c5_end]

    return cut


_register("resnet18", tvm.resnet18, _cut_resnet, {"c4": 256, "c5": 512})
_register("resnet50", tvm.resnet50, _cut_resnet, {"c4": 1024, "c5": 2048})
_register("resnet101", tvm.resnet101, _cut_resnet, {"c4": 1024, "c5": 2048})
_register("vgg16", tvm.vgg16, _slicer(24, 31), {"c4": 512, "c5": 512})
_register("mobilenet_v3_small", tvm.mobilenet_v3_small, _slicer(9, 13), {"c4": 48, "c5": 576})
_register("mobilenet_v3_large", tvm.mobilenet_v3_large, _slicer(13, 17), {"c4": 112, "c5": 960})


def check_backbone(name: str, feature: str) -> BackboneSpec:
    """The spec of ``name``; :class:`UserError` listing valid names/features otherwise."""
    spec = BACKBONES.lookup(name)
    if feature not in FEATURE_STRIDES:
        raise UserError(
            f"unknown feature {feature!r}; valid features: {', '.join(FEATURE_STRIDES)}"
        )
    return spec


def build_backbone(name: str, feature: str, pretrained: Path | None = None) -> nn.Module:
    """The trunk of backbone ``name`` up to ``feature``.

    Args:
        pretrained: a torchvision state dict of the *full* model saved with ``torch.save``
            (e.g. ImageNet weights downloaded elsewhere); loaded before cutting.
    """
    spec = check_backbone(name, feature)
    model = spec.build()
    if pretrained is not None:
        model.load_state_dict(_read_state_dict(Path(pretrained), name))
    return spec.cut(model, feature)


def _read_state_dict(path: Path, name: str) -> dict[str, torch.Tensor]:
    if not path.is_file():
        raise UserError(
            f"pretrained weights {path} not found; give a torchvision {name} state dict"
        )
    try:
        state = load_tensors(path)
    except UnsafeFileError as error:
        raise UserError(f"pretrained weights: {error}; give a torchvision state dict") from None
    except Exception as error:  # any unreadable file: corrupt zip, pickle, truncation
        raise UserError(
            f"cannot read pretrained weights {path} ({type(error).__name__}): the file is "
            f"damaged or not a torch file; give a torchvision {name} state dict"
        ) from None
    reference = BACKBONES[name].build().state_dict()
    if not isinstance(state, dict) or set(state) != set(reference):
        raise UserError(f"{path} is not a torchvision {name} state dict (keys do not match)")
    return state
