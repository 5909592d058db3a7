"""The ``mwnav`` command: a thin dispatcher to the module that owns each sub-command.

Each sub-command lives beside the code it exercises and exposes ``main(argv) -> int``; this file
maps names to those functions, imported lazily so that ``mwnav bench ordering`` does not pay for
CasADi or pymunk, and keeps the contract every command shares:

- exit 0: the command (or mission) succeeded; 1: it finished without success;
- exit 2: bad input or usage, one line on stderr naming the flag or field, the value and what is
  allowed (:mod:`mwnav.arguments`: argparse ``type=`` checks, :class:`~mwnav.arguments.
  UsageError` for what only a combination of flags makes bad);
- exit 3: an unexpected internal error, one line; ``--debug`` (``mwnav --debug run ...`` or after
  the sub-command) prints the traceback as well.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import signal
import sys
import traceback

from mwnav.arguments import EXIT_CODES, UsageError, fail
from mwnav.checks import InvalidSetting
from mwnav.cli.interrupt import exit_after_cleanup, is_the_command, raise_on_interrupt

COMMANDS: dict[str, tuple[str, str]] = {
    "run": ("mwnav.cli.run", "one mission in an unknown world: metrics, --png, --html, --json"),
    "bench ordering": ("mwnav.benchmarks.ordering", "waypoint ordering: time, memory, cost gap"),
    "bench mpc": ("mwnav.benchmarks.mpc", "MPC transcriptions and solvers: ms per solve"),
    "bench mission": ("mwnav.benchmarks.mission", "closed loop: real-time factor, time per tick"),
    "bench soak": ("mwnav.benchmarks.soak", "unseen worlds under sensor noise: failures, worst"),
    "bench compare": ("mwnav.benchmarks.compare", "two checkouts, same missions: speed-up"),
    "bench irsim": ("mwnav.benchmarks.irsim", "LiDAR scan and physics step beside ir-sim"),
    "bench consistency": ("mwnav.benchmarks.consistency", "pose filter honesty: NEES and NIS"),
    "bench narrow": ("mwnav.benchmarks.narrow", "one-cell corridors: where contact begins"),
    "table1": ("mwnav.experiments.table1", "paper Table I: the eight feature combinations"),
    "table2": ("mwnav.experiments.table2", "paper Table II: ordering accuracy and time"),
    "fig6": ("mwnav.experiments.fig6", "paper Fig. 6: probabilistic accuracy against gamma"),
    "fig7": ("mwnav.experiments.fig7", "paper Fig. 7: optimal orders in the reduced space"),
    "grade": ("mwnav.course.grade", "run a student's notebook (or a folder) and score it"),
}


# Commands whose options live in a light module of their own: they are parsed (usage errors,
# --help) before the command's module, and what it imports, loads.
PARSERS: dict[str, str] = {"bench soak": "mwnav.benchmarks.soak_cli"}


def _usage() -> str:
    lines = [
        "usage: mwnav [--debug] COMMAND [options]   (mwnav COMMAND --help for its options)",
        "",
    ]
    width = max(map(len, COMMANDS)) + 2
    lines += [f"  {name:<{width}}{text}" for name, (_, text) in COMMANDS.items()]
    return "\n".join([*lines, "", EXIT_CODES])


def _split_debug(argv: list[str]) -> tuple[list[str], bool]:
    """``argv`` without ``--debug`` (anywhere before a ``--``), and whether it was there."""
    end = argv.index("--") if "--" in argv else len(argv)
    kept = [a for a in argv[:end] if a != "--debug"] + argv[end:]
    return kept, len(kept) != len(argv)


def _interrupted(prog: str) -> int:
    """One line and exit code 130 (128 + SIGINT); a second Ctrl-C no longer interrupts the exit."""
    with contextlib.suppress(ValueError):  # ValueError: not the main thread
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    print(f"{prog}: interrupted", file=sys.stderr)
    return 130


def _pipe_closed() -> int:
    # Point stdout at /dev/null so Python's own flush at exit does not complain again.
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return 141  # 128 + SIGPIPE, what a shell reports for a command cut off by a pipe


def _run(name: str, argv: list[str], debug: bool) -> int:
    prog = f"mwnav {name}"
    try:
        if name in PARSERS:
            importlib.import_module(PARSERS[name]).build_parser().parse_args(argv)
        module = importlib.import_module(COMMANDS[name][0])
        code = module.main(argv)
    except SystemExit as exit_:  # argparse: --help (0) or a usage error (2, already printed)
        code = exit_.code
        return code if isinstance(code, int) else (0 if code is None else fail(prog, code))
    except (UsageError, InvalidSetting) as err:  # bad input found after parsing: one line, exit 2
        return fail(prog, str(err))
    except KeyboardInterrupt:
        return _interrupted(prog)
    except BrokenPipeError:  # `mwnav run | head`: the reader left; nothing more to say
        return _pipe_closed()
    except Exception as err:  # the contract: one line and exit 3, the traceback only on request
        if _during_interrupt(err):  # a library's clean-up failing half way through Ctrl-C
            return _interrupted(prog)
        if debug:
            traceback.print_exc()
        first = (str(err).strip().splitlines() or [""])[0][:200]
        hint = "" if debug else "; rerun with mwnav --debug for the traceback"
        print(f"{prog}: internal error: {type(err).__name__}: {first}{hint}", file=sys.stderr)
        return 3
    return int(code or 0)


def _during_interrupt(err: BaseException) -> bool:
    """Whether ``err`` was raised while a Ctrl-C was being handled.

    An interrupt that lands inside a library (matplotlib saving a figure, say) may leave it half
    updated, and its ``finally`` clean-up then raises an error of its own, with the
    KeyboardInterrupt as its context: that is the interrupt, not an internal error.
    """
    seen: set[int] = set()
    cause: BaseException | None = err
    while cause is not None and id(cause) not in seen:
        if isinstance(cause, KeyboardInterrupt):
            return True
        seen.add(id(cause))
        cause = cause.__cause__ or cause.__context__
    return False


def main(argv: list[str] | None = None) -> int:
    """Run ``mwnav`` with ``argv`` (default ``sys.argv[1:]``) and return the exit code.

    Ctrl-C at any moment: one line, ``mwnav: interrupted``, and exit code 130 (128 + SIGINT).
    """
    args = list(sys.argv[1:] if argv is None else argv)
    command = argv is None and is_the_command()  # the program, not a call from Python code
    if command:
        raise_on_interrupt()  # until the command is done: KeyboardInterrupt, handled below
    try:
        code = _main(args)
        if command:  # written whole before the last moments, where Ctrl-C exits at once
            sys.stdout.flush()
            sys.stderr.flush()
            exit_after_cleanup(code, _prog(args))
    except KeyboardInterrupt:  # outside a command's own handling: usage, printing, flushing
        code = _interrupted(_prog(args))
    except BrokenPipeError:  # `mwnav --help | head`
        code = _pipe_closed()
        if command:
            exit_after_cleanup(code, _prog(args))
    if code == 130 and argv is None:
        # CPython 3.11 marks an interrupt that landed inside eval() (numpy's f2py, imported by
        # scipy, evaluates strings) as unhandled and kills itself with SIGINT at exit, whatever
        # was caught: leave now, with the exit code the contract promises.
        with contextlib.suppress(Exception):
            sys.stdout.flush()
            sys.stderr.flush()
        os._exit(130)
    return code


def _prog(argv: list[str]) -> str:
    """``mwnav COMMAND`` for the command ``argv`` names, else ``mwnav``."""
    argv, _ = _split_debug(argv)
    names = [" ".join(argv[:words]) for words in (2, 1) if len(argv) >= words]
    return next((f"mwnav {name}" for name in names if name in COMMANDS), "mwnav")


def _main(argv: list[str]) -> int:
    argv, debug = _split_debug(argv)
    for words in (2, 1):
        name = " ".join(argv[:words])
        if len(argv) >= words and name in COMMANDS:
            return _run(name, argv[words:], debug)
    if argv and argv[0] in ("-h", "--help"):
        print(_usage())
        return 0
    if argv and argv[0] == "bench":
        names = ", ".join(name.split()[1] for name in COMMANDS if name.startswith("bench "))
        what = f"unknown benchmark {argv[1]!r}:" if len(argv) > 1 else "which benchmark?"
        return fail("mwnav bench", f"{what} choose one of {names} (mwnav bench NAME --help)")
    if argv:
        return fail("mwnav", f"unknown command {' '.join(argv[:2])!r}: see mwnav --help")
    return fail("mwnav", "which command? see mwnav --help")


if __name__ == "__main__":
    raise SystemExit(main())
