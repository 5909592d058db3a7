"""The ``mwnav`` command: a thin dispatcher to the module that owns each sub-command.

Each sub-command lives beside the code it exercises and exposes ``main(argv) -> int``; this file
only maps names to those functions, imported lazily so that ``mwnav bench ordering`` does not
pay for CasADi or pymunk.
"""

from __future__ import annotations

import importlib
import sys

COMMANDS: dict[str, tuple[str, str]] = {
    "run": ("mwnav.run_cli", "one mission in an unknown world: metrics, --png, --html, --json"),
    "bench ordering": ("mwnav.benchmarks.ordering", "waypoint ordering: time, memory, cost gap"),
    "bench mpc": ("mwnav.benchmarks.mpc", "MPC transcriptions and solvers: ms per solve"),
    "bench mission": ("mwnav.benchmarks.mission", "closed loop: real-time factor, time per tick"),
    "bench soak": ("mwnav.benchmarks.soak", "unseen worlds under sensor noise: failures, worst"),
    "table1": ("mwnav.experiments.table1", "paper Table I: the eight feature combinations"),
    "table2": ("mwnav.experiments.table2", "paper Table II: ordering accuracy and time"),
    "fig6": ("mwnav.experiments.fig6", "paper Fig. 6: probabilistic accuracy against gamma"),
    "fig7": ("mwnav.experiments.fig7", "paper Fig. 7: optimal orders in the reduced space"),
}


def _usage() -> str:
    lines = ["usage: mwnav COMMAND [options]   (mwnav COMMAND --help for its options)", ""]
    lines += [f"  {name:<16} {text}" for name, (_, text) in COMMANDS.items()]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run ``mwnav`` with ``argv`` (default ``sys.argv[1:]``) and return the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    for words in (2, 1):
        name = " ".join(argv[:words])
        if len(argv) >= words and name in COMMANDS:
            module = importlib.import_module(COMMANDS[name][0])
            return int(module.main(argv[words:]) or 0)
    if argv and argv[0] in ("-h", "--help"):
        print(_usage())
        return 0
    print(_usage(), file=sys.stderr)
    if argv:
        print(f"\nmwnav: unknown command {' '.join(argv[:2])!r}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    raise SystemExit(main())
