"""Errors a user can cause and fix; the CLI prints them as one line and exits with code 2."""


class UserError(Exception):
    """A mistake in what the user asked for: bad arguments, missing files, unusable input.

    The message must say what was wrong, what is valid, and what to do.
    """


class RunInterrupted(Exception):
    """A run stopped by a signal after writing what it had done; the CLI prints the message
    (which says how to continue) and exits with ``128 + signal_number`` (130, 143)."""

    def __init__(self, signal_number: int, message: str) -> None:
        super().__init__(message)
        self.signal_number = signal_number


def opengl_backend_error(detail: object) -> UserError:
    """The error for a rendering backend that does not work, naming the ones to try."""
    import os

    backend = os.environ.get("MUJOCO_GL", "")
    return UserError(
        f"no working OpenGL backend (MUJOCO_GL={backend!r}: {detail}); try MUJOCO_GL=egl "
        "(headless, Mesa or NVIDIA), MUJOCO_GL=osmesa (software) or MUJOCO_GL=glfw (with a "
        "display)"
    )
