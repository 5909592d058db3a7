"""Ctrl-C outside a command's own handling: one line, ``PROG: interrupted``, and exit code 130.

A command turns Ctrl-C into :class:`KeyboardInterrupt` and cleans up (:func:`mwnav.cli.main.
main`). Before it runs (while ``mwnav`` imports) and after it is done (its output flushed, the
interpreter shutting down) there is nothing to clean up, and a :class:`KeyboardInterrupt` would
print a traceback or make the process die from the signal: :func:`leave_on_interrupt` exits at
once instead. This module imports only the standard library, so that it is in place before the
rest of the command line loads.
"""

from __future__ import annotations

import atexit
import contextlib
import functools
import os
import signal
import sys

__all__ = ["exit_after_cleanup", "is_the_command", "leave_on_interrupt", "raise_on_interrupt"]

_MAIN_PACKAGES = (("mwnav",), ("mwnav", "cli"))  # python -m mwnav, python -m mwnav.cli


def is_the_command() -> bool:
    """Whether this process is the ``mwnav`` program (``mwnav``, ``python -m mwnav[.cli]``).

    A notebook or a test that imports :mod:`mwnav.cli` keeps its own Ctrl-C.

    Examples
    --------
    >>> is_the_command()  # under pytest or a doctest runner
    False
    """
    # While ``python -m`` locates its module (importing the packages on the way) argv[0] is "-m".
    path = sys.argv[0] if sys.argv else ""
    ours = os.path.basename(path) in ("mwnav", "mwnav.exe", "-m") or any(
        path.endswith(os.path.join(*package, "__main__.py")) for package in _MAIN_PACKAGES
    )
    if not ours:
        return False
    handler = signal.getsignal(signal.SIGINT)
    return handler is signal.default_int_handler or getattr(handler, "func", None) is _leave


def _leave(prog: str, signum: int, frame: object) -> None:
    # os.write: no Python buffer that the interrupt may have caught half way through a write.
    os.write(2, f"{prog}: interrupted\n".encode())
    os._exit(130)


def leave_on_interrupt(prog: str = "mwnav") -> None:
    """From now on Ctrl-C writes ``PROG: interrupted`` to stderr and exits with code 130 at once.

    Only for the moments with nothing to clean up: stdout must be flushed (or empty).
    """
    with contextlib.suppress(ValueError):  # ValueError: not the main thread, not the program
        signal.signal(signal.SIGINT, functools.partial(_leave, prog))


def raise_on_interrupt() -> None:
    """Ctrl-C raises :class:`KeyboardInterrupt` again, Python's default, for a command to handle."""
    with contextlib.suppress(ValueError):
        signal.signal(signal.SIGINT, signal.default_int_handler)


class _LastExit:
    """The exit code, once the command is done: the interpreter's own shutdown is not waited for.

    Registered with :mod:`atexit` before anything else, it runs after every other exit function
    (worker pools, temporary folders), and then leaves with :func:`os._exit`. Past that point
    CPython frees its modules with the default SIGINT action back in place, so a Ctrl-C there
    would kill the process with no word on stderr.
    """

    def __init__(self) -> None:
        self.code: int | None = None  # None: not the program, or the command never finished
        atexit.register(self)

    def __call__(self) -> None:
        if self.code is not None:
            with contextlib.suppress(Exception):  # nothing left to say on a closed stream
                sys.stdout.flush()
                sys.stderr.flush()
            os._exit(self.code)


_LAST_EXIT = _LastExit()


def exit_after_cleanup(code: int, prog: str) -> None:
    """Exit with ``code`` once the exit functions have run; Ctrl-C until then: ``PROG:
    interrupted`` and 130 (:func:`leave_on_interrupt`). Call when the command's output is
    flushed, then return ``code`` (``sys.exit`` runs the exit functions)."""
    _LAST_EXIT.code = code
    leave_on_interrupt(prog)
