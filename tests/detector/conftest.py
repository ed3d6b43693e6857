"""Shared fixtures of the detector tests: torch on at most 2 threads (a shared 2-core CPU)."""

import torch

torch.set_num_threads(min(2, torch.get_num_threads()))
