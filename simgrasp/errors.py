"""Errors a user can cause and fix; the CLI prints them as one line and exits with code 2."""


class UserError(Exception):
    """A mistake in what the user asked for: bad arguments, missing files, unusable input.

    The message must say what was wrong, what is valid, and what to do.
    """
