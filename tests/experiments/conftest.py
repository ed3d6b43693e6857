"""The detector tests' torch settings (one thread) apply to the experiments too."""

from tests.detectors.conftest import one_torch_thread  # noqa: F401
