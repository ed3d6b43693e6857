"""Command-line interface: ``simgrasp <command> ...``. See :mod:`simgrasp.cli.main`."""
