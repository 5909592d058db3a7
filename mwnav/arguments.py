"""Checked command-line input for every ``mwnav`` command: one parser class, ``type=`` functions.

The contract (:mod:`mwnav.cli.main`): exit 0 when the command succeeded, 1 when it finished without
success, 2 for bad input, with ONE line on stderr naming the flag, the value and what is allowed,
and 3 for an internal error. This module gives the pieces a command needs for the exit-2 part:

- :func:`command_parser`, the one builder of every command's parser: a :class:`Parser`, an
  ``argparse.ArgumentParser`` whose errors are one line (no usage block);
- ``type=`` functions that refuse NaN, infinities and out-of-range numbers while parsing, in
  the words of :mod:`mwnav.checks`: :func:`int_range`, :func:`float_range`, :data:`world_seed`,
  :data:`job_count`, and output paths by kind: :func:`output_file`, :func:`output_dir`;
- :class:`UsageError`, raised after parsing for input that only a combination of flags makes bad
  (``mwnav`` prints it as one line and exits 2); :func:`prepare_outputs` creates the folders of the
  output paths (or refuses them) before any work starts.

Examples
--------
>>> p = Parser(prog="demo")
>>> _ = p.add_argument("--gamma", type=float_range(1.0), default=2.0)
>>> _ = p.add_argument("--png", type=output_file(*FIGURE_SUFFIXES))
>>> p.parse_args(["--gamma", "3"]).gamma
3.0
>>> p.parse_args(["--gamma", "nan"])
Traceback (most recent call last):
...
SystemExit: 2
>>> output_file(".json")("out.txt")
Traceback (most recent call last):
...
argparse.ArgumentTypeError: 'out.txt' must end in .json
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import importlib
import os
import re
import sys
import tempfile
from collections.abc import Callable, Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any, NoReturn

from mwnav import checks

__all__ = [
    "EXIT_CODES",
    "FAULT_NAMES",
    "FIGURE_SUFFIXES",
    "METHOD_NAMES",
    "NOISE_NAMES",
    "OwnedNames",
    "OwnedValue",
    "Parser",
    "SOLVER_NAMES",
    "UsageError",
    "command_parser",
    "fail",
    "float_range",
    "int_range",
    "job_count",
    "namespace_outputs",
    "output_dir",
    "output_file",
    "parse_obstacles",
    "prepare_outputs",
    "scheduler_address",
    "world_seed",
    "written_whole",
    "shown",
]

#: What ``mwnav`` returns; printed in ``mwnav run --help`` and the README.
EXIT_CODES = (
    "exit codes: 0 success; 1 finished without success (a waypoint or the goal not reached); "
    "2 bad input or usage (one line on stderr naming the flag or field); "
    "3 internal error (one line; the traceback with mwnav --debug)"
)
FIGURE_SUFFIXES = (".png", ".pdf", ".svg")  # what mwnav.viz.save_figure writes by suffix
# Local worker processes a command may start: beyond a few per core they only compete for it
# (and a typo such as --jobs 99999 would start that many processes).
MAX_JOBS = 4 * (os.cpu_count() or 1)
MAX_MISSION_TIME = 3600.0  # simulated seconds: ~24 000 ticks of records; a paper mission ~60 s


_NUMBER = re.compile(r"^-\d+$|^-\d*\.\d+$")  # what argparse takes for a negative number


class UsageError(ValueError):
    """Bad command-line input found after parsing; ``mwnav`` prints it as one line, exit code 2."""


def _one_line_error(self: argparse.ArgumentParser, message: str) -> NoReturn:
    # argparse prints the whole usage block before the message; one line names the problem.
    self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


class Parser(argparse.ArgumentParser):
    """``argparse.ArgumentParser`` with one-line errors: ``PROG: error: MESSAGE (see PROG --help)``.

    Build a command's parser with :func:`command_parser`, which gives it its name, summary and
    the exit codes as well.

    Examples
    --------
    >>> import contextlib, io
    >>> err = io.StringIO()
    >>> with contextlib.redirect_stderr(err), contextlib.suppress(SystemExit):
    ...     Parser(prog="mwnav demo").parse_args(["--nope"])
    >>> err.getvalue()
    'mwnav demo: error: unrecognized arguments: --nope (see mwnav demo --help)\\n'
    >>> p = Parser(prog="mwnav demo")
    >>> _ = p.add_argument("path")
    >>> err = io.StringIO()
    >>> with contextlib.redirect_stderr(err), contextlib.suppress(SystemExit):
    ...     p.parse_args(["--nope"])  # the unknown flag is named, not the missing path
    >>> err.getvalue()
    'mwnav demo: error: unrecognized arguments: --nope (see mwnav demo --help)\\n'
    """

    def parse_known_args(self, args=None, namespace=None):  # type: ignore[override]
        # Kept for error(): a missing positional is reported only when no flag is unknown.
        self.parsing = list(sys.argv[1:] if args is None else args)
        return super().parse_known_args(args, namespace)

    def unknown_flags(self, args: Sequence[str]) -> list[str]:
        """The words of ``args`` that look like a flag this parser does not know (before ``--``).

        Examples
        --------
        >>> p = Parser(prog="mwnav demo")
        >>> _ = p.add_argument("--seed", type=int)
        >>> p.unknown_flags(["--seed=-1", "--se", "-1", "--bogus", "x", "--", "--later"])
        ['--bogus']
        """
        known = [s for action in self._actions for s in action.option_strings]
        unknown = []
        for arg in args:
            if arg == "--":
                break
            if arg[:1] not in self.prefix_chars or len(arg) < 2 or _NUMBER.match(arg):
                continue  # a value, a positional or a negative number
            flag = arg.split("=", 1)[0]
            abbreviates = self.allow_abbrev and flag.startswith("--")
            if flag not in known and not (abbreviates and any(k.startswith(flag) for k in known)):
                unknown.append(arg)
        return unknown

    def error(self, message: str) -> NoReturn:  # type: ignore[override]
        """Print one line and exit 2; an unknown flag is named before a missing argument."""
        if message.startswith("the following arguments are required"):
            unknown = self.unknown_flags(getattr(self, "parsing", []))
            if unknown:
                message = f"unrecognized arguments: {' '.join(unknown)}"
        _one_line_error(self, message)


def command_parser(name: str, doc: str | None, *, epilog: str = EXIT_CODES) -> Parser:
    """The parser of ``mwnav NAME``: one-line errors, the first paragraph of ``doc`` as its
    description, the exit codes (or ``epilog``) under the options. Every command builds its
    parser with it.

    Examples
    --------
    >>> p = command_parser("bench demo", "Time a demo.\\n\\nDetails nobody reads.")
    >>> p.prog, p.description
    ('mwnav bench demo', 'Time a demo.')
    """
    summary = " ".join((doc or "").strip().split("\n\n")[0].split())
    return Parser(prog=f"mwnav {name}", description=summary or None, epilog=epilog)


shown = checks.shown


def int_range(lo: int | None = None, hi: int | OwnedValue | None = None) -> Callable[[str], int]:
    """An argparse ``type=``: an integer in ``[lo, hi]`` (either end optional; ``hi`` may be an
    :class:`OwnedValue`, read when a value is first checked).

    Examples
    --------
    >>> int_range(0)("7"), int_range(0, 9)("-0")
    (7, 0)
    >>> int_range(0)("-5")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be an int >= 0, got '-5'
    """

    def parse(text: str) -> int:
        top = hi.value if isinstance(hi, OwnedValue) else hi
        # Long digit strings are refused by length: int() of 5000 digits raises its own error.
        try:
            return checks.integer(int(text) if len(text) <= 30 else None, "", lo=lo, hi=top)
        except (ValueError, checks.InvalidSetting):
            allowed = checks.describe_int(lo, top)
            raise argparse.ArgumentTypeError(f"must be {allowed}, got {shown(text)}") from None

    parse.__name__ = "integer"
    return parse


def float_range(
    lo: float | None = None, hi: float | None = None, *, open_lo: bool = False
) -> Callable[[str], float]:
    """An argparse ``type=``: a finite number in ``[lo, hi]`` (``(lo, hi]`` with ``open_lo``).

    Examples
    --------
    >>> float_range(0, open_lo=True)("1e-3")
    0.001
    >>> float_range(1.0)("inf")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be a finite real number >= 1, got 'inf'
    >>> float_range(0, 10, open_lo=True)("0")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be a finite real number in (0, 10], got '0'
    """
    allowed = checks.describe_real(lo=lo, hi=hi, lo_open=open_lo)

    def parse(text: str) -> float:
        try:
            value = float(text) if len(text) <= 40 else None
            return checks.real(value, "", lo=lo, hi=hi, lo_open=open_lo)  # type: ignore[return-value]
        except (ValueError, checks.InvalidSetting):
            raise argparse.ArgumentTypeError(f"must be {allowed}, got {shown(text)}") from None

    parse.__name__ = "number"
    return parse


#: ``--seed``: the seeds ``GridWorld.random`` and numpy take.
world_seed = int_range(0, 2**32 - 1)
#: ``--jobs``: local worker processes, at most :data:`MAX_JOBS`.
job_count = int_range(1, MAX_JOBS)


class OwnedNames(Sequence[str]):
    """The names another module owns (``SOLVERS``, ``NOISE_PRESETS``...), imported when first used.

    A parser's ``choices=``: the owner (CasADi, pymunk...) loads only when a value is checked
    against the names or ``--help`` lists them, so usage errors about other flags answer at once.

    Examples
    --------
    >>> solvers = OwnedNames("mwnav.mpc.config", "SOLVERS")
    >>> "rti" in solvers, list(solvers)
    (True, ['ipopt', 'fatrop', 'rti'])
    """

    def __init__(self, module: str, attribute: str) -> None:
        self.module, self.attribute = module, attribute

    @functools.cached_property
    def names(self) -> tuple[str, ...]:
        """The owner's names (a dict's keys, or a tuple's items), imported now."""
        return tuple(getattr(importlib.import_module(self.module), self.attribute))

    def __getitem__(self, index):  # type: ignore[override]
        return self.names[index]

    def __len__(self) -> int:
        return len(self.names)

    def __contains__(self, value: object) -> bool:
        return value in self.names

    def __iter__(self) -> Iterator[str]:
        return iter(self.names)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Sequence) and tuple(self) == tuple(other)

    def __hash__(self) -> int:
        return hash((self.module, self.attribute))

    def __repr__(self) -> str:
        return f"OwnedNames({self.module}.{self.attribute})"


class OwnedValue:
    """A constant another module owns (``mwnav.world.MAX_SIZE``...), imported when first read.

    Examples
    --------
    >>> OwnedValue("mwnav.world.generate", "MAX_SIZE").value
    200
    """

    def __init__(self, module: str, attribute: str) -> None:
        self.module, self.attribute = module, attribute

    @functools.cached_property
    def value(self) -> Any:
        """The owner's value, imported now."""
        return getattr(importlib.import_module(self.module), self.attribute)


# The names commands offer, from their owners; give such an option a ``metavar`` (argparse lists
# the choices in the usage line otherwise, which imports the owner when the parser is built).
NOISE_NAMES = OwnedNames("mwnav.sim.noise", "NOISE_PRESETS")
FAULT_NAMES = OwnedNames("mwnav.sim.faults", "FAULT_PRESETS")
SOLVER_NAMES = OwnedNames("mwnav.mpc.config", "SOLVERS")
METHOD_NAMES = OwnedNames("mwnav.ordering.methods", "METHODS")


def _argument_error(err: checks.InvalidSetting) -> argparse.ArgumentTypeError:
    return argparse.ArgumentTypeError(str(err).strip())


def output_file(*suffixes: str) -> Callable[[str], Path]:
    """An argparse ``type=``: a file to write, ending in one of ``suffixes`` (case-insensitive).

    Refuses, while parsing, a wrong suffix, an existing directory, a name too long for the file
    system and a path under an existing file (:func:`mwnav.checks.path_to_write`);
    :func:`prepare_outputs` then creates the folder and checks that it can be written.

    Examples
    --------
    >>> output_file(".json")("out.txt")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: 'out.txt' must end in .json
    """

    def parse(text: str) -> Path:
        try:
            return checks.path_to_write(text, "", suffixes=suffixes)
        except checks.InvalidSetting as err:
            raise _argument_error(err) from None

    parse.__name__ = "output file"
    return parse


def output_dir(text: str) -> Path:
    """An argparse ``type=``: a folder to write into (created by :func:`prepare_outputs`).

    Examples
    --------
    >>> output_dir("results/new")
    PosixPath('results/new')
    """
    try:
        return checks.folder_to_write(text, "")
    except checks.InvalidSetting as err:
        raise _argument_error(err) from None


def _probe(folder: Path) -> None:
    """Create and delete a file in ``folder``: the only reliable write test (root, /proc)."""
    with tempfile.NamedTemporaryFile(dir=folder, prefix=".mwnav-write-test-"):
        pass


def prepare_outputs(outputs: dict[str, Path | None], *, folders: Iterable[str] = ()) -> None:
    """Create the folders of ``outputs`` (flag -> path) and check they can be written.

    ``folders`` names the flags whose path is itself a folder (``--out``). Raises
    :class:`UsageError` naming the flag, what failed (creating the folder, creating a file in
    it, writing the file) and the operating system's reason.

    Examples
    --------
    >>> prepare_outputs({"--out": Path("/proc/mwnav-out")}, folders=["--out"])
    Traceback (most recent call last):
    ...
    mwnav.arguments.UsageError: --out '/proc/mwnav-out': cannot create the folder ...
    """
    folders = set(folders)
    for flag, path in outputs.items():
        if path is None:
            continue
        folder = path if flag in folders else path.parent
        step = f"cannot create the folder {str(folder)!r}"
        try:
            folder.mkdir(parents=True, exist_ok=True)
            step = f"cannot create a file in {str(folder)!r}"
            _probe(folder)
            step = "cannot write the file"
            if path.exists() and not os.access(path, os.W_OK):
                raise PermissionError(f"{path} is read-only")
        except OSError as err:
            reason = err.strerror or str(err)
            raise UsageError(f"{flag} {str(path)!r}: {step}: {reason}") from None


@contextlib.contextmanager
def written_whole(path: Path) -> Iterator[Path]:
    """A temporary name beside ``path`` to write to; renamed to ``path`` once the block is done.

    Interrupted (Ctrl-C) or failed, the block leaves neither ``path`` nor a half-written file:
    readers see the old file or the whole new one (a rename within a folder is atomic). The
    temporary name keeps the suffix, which writers such as ``save_figure`` go by.

    Examples
    --------
    >>> import tempfile
    >>> out = Path(tempfile.mkdtemp()) / "m.json"
    >>> with written_whole(out) as tmp:
    ...     _ = tmp.write_text("{}")
    >>> out.read_text(), sorted(p.name for p in out.parent.iterdir())
    ('{}', ['m.json'])
    """
    tmp = path.with_name(f".{path.stem}.partial-{os.getpid()}{path.suffix}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def fail(prog: str, message: str) -> int:
    """Print ``PROG: error: MESSAGE`` as one line on stderr and return exit code 2."""
    print(f"{prog}: error: {' '.join(str(message).split())}", file=sys.stderr)
    return 2


def namespace_outputs(args: Any, flags: Iterable[str]) -> dict[str, Path | None]:
    """``{"--png": args.png, ...}`` for the given flag names that ``args`` has."""
    return {f: getattr(args, f.lstrip("-").replace("-", "_"), None) for f in flags}


def scheduler_address(text: str) -> str:
    """A Dask scheduler address ``tcp://host:port`` (or ``host:port``), checked before any work.

    Examples
    --------
    >>> scheduler_address("tcp://10.0.0.5:8786")
    'tcp://10.0.0.5:8786'
    >>> scheduler_address("foo")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: must be an address tcp://host:port, got 'foo'
    """
    rest = text.split("://", 1)[1] if "://" in text else text
    host, _, port = rest.rpartition(":")
    if not (host and port.isdigit() and 0 < int(port) < 65536 and text.count("://") <= 1):
        raise argparse.ArgumentTypeError(f"must be an address tcp://host:port, got {shown(text)}")
    return text


def parse_obstacles(text: str) -> int | tuple[int, int]:
    """``--obstacles``: ``N`` or an inclusive range ``LO-HI``, non-negative integers."""
    parts = text.split("-") if "-" in text.strip("-") else [text]
    try:
        values = [int(p) for p in parts if len(p) <= 9]
    except ValueError:
        values = []
    if len(values) != len(parts) or len(values) > 2 or min(values, default=-1) < 0:
        raise argparse.ArgumentTypeError(
            f"must be an integer N or a range LO-HI of integers >= 0, got {shown(text)}"
        )
    if len(values) == 2 and values[0] > values[1]:
        raise argparse.ArgumentTypeError(f"range LO-HI needs LO <= HI, got {text!r}")
    return values[0] if len(values) == 1 else (values[0], values[1])
