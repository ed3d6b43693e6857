"""Shared settings of the detector tests.

Every test starts with torch on one thread (the CLI commands under test may change it): the
test machine's 2 cores are shared with other work, and a 2-thread torch whose second thread
is descheduled waits at every barrier (measured: the learning test takes ~50 s on 1 thread
under load, ~160 s on 2).
"""

import pytest
import torch


@pytest.fixture(autouse=True)
def one_torch_thread():
    torch.set_num_threads(1)
