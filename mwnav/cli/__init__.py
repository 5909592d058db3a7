"""The ``mwnav`` command line: the dispatcher, the shared argument checks, and ``mwnav run``.

Only :mod:`~mwnav.cli.main` and :mod:`~mwnav.arguments` load for ``mwnav --help``; each
sub-command imports what it needs when it runs.
"""

from mwnav.cli.main import main

__all__ = ["main"]
