"""The ``mwnav`` command line: the dispatcher, the shared argument checks, and ``mwnav run``.

Only :mod:`~mwnav.cli.main` and :mod:`~mwnav.arguments` load for ``mwnav --help``; each
sub-command imports what it needs when it runs.
"""

from mwnav.cli.interrupt import is_the_command, leave_on_interrupt

if is_the_command():  # first, so that Ctrl-C while the rest loads is one line and exit 130 too
    leave_on_interrupt()

from mwnav.cli.main import main  # noqa: E402

__all__ = ["main"]
