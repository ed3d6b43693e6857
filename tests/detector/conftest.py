"""Shared settings of the detector tests.

torch runs on one thread: the test machine's 2 cores are shared with other work, and a
2-thread torch whose second thread is descheduled waits at every barrier (measured: the
learning test takes ~60 s on 1 thread under load, ~160 s on 2).
"""

import torch

torch.set_num_threads(1)
