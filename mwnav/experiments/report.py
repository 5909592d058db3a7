"""What an experiment writes: its aggregate CSV, its markdown report and its figure.

Every command ends the same way: the table as a CSV (:func:`write_csv`), a markdown page with a
title, the table and notes below it (:func:`markdown_report`, written with :func:`write_text`),
and a PNG drawn in :func:`saved_figure` (one size convention, one resolution). Each file is
written to a temporary file beside it and renamed over the old one (:func:`atomic_path`), so a
run stopped at any moment leaves the old file or the new one, never half of one. Fig. 6 and
Fig. 7 draw the same kind of figure, a solid and a dotted curve against gamma per N:
:func:`plot_against_gamma`.
"""

from __future__ import annotations

import csv
import os
import secrets
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "markdown_table",
    "markdown_report",
    "cost_note",
    "atomic_path",
    "write_csv",
    "write_text",
    "saved_figure",
    "plot_against_gamma",
]


def markdown_table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """A GitHub markdown table.

    Examples
    --------
    >>> from mwnav.experiments.report import markdown_table
    >>> print(markdown_table(["n", "acc"], [[8, "100 %"]]))
    | n | acc |
    |---|---|
    | 8 | 100 % |
    """
    lines = ["| " + " | ".join(map(str, header)) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(map(str, row)) + " |" for row in rows]
    return "\n".join(lines)


def markdown_report(
    title: str, header: Sequence[str], rows: Iterable[Sequence[Any]], notes: Iterable[str]
) -> str:
    """A results page: ``# title``, the table, then the notes as a bullet list.

    Examples
    --------
    >>> from mwnav.experiments.report import markdown_report
    >>> print(markdown_report("Table X", ["n"], [[8]], ["one note"]), end="")
    # Table X
    <BLANKLINE>
    | n |
    |---|
    | 8 |
    <BLANKLINE>
    - one note
    """
    bullets = "\n".join(f"- {t}" for t in notes)
    return f"# {title}\n\n" + markdown_table(header, rows) + "\n\n" + bullets + "\n"


_COST_NOTES = {
    "hops": "Grid-step costs: the fewest 4-connected steps between two cells on the true "
    "obstacle map (Section IV's distance between nodes; the authors' code ranks by A* path "
    "length), the paper's reading",
    "euclidean": "Euclidean costs (straight lines, as eq. 1-2 write them)",
    "manhattan": "Manhattan costs (grid steps ignoring obstacles)",
}


def cost_note(cost: str, *, otherwise: str = ".") -> str:
    """The note naming the waypoint distance; ``otherwise`` ends it when it is not the paper's.

    Examples
    --------
    >>> from mwnav.experiments.report import cost_note
    >>> cost_note("manhattan")
    'Manhattan costs (grid steps ignoring obstacles).'
    >>> cost_note("hops").endswith("the paper's reading.")
    True
    """
    if cost not in _COST_NOTES:
        raise ValueError(f"unknown cost {cost!r}: choose one of {sorted(_COST_NOTES)}")
    return _COST_NOTES[cost] + ("." if cost == "hops" else otherwise)


@contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """A temporary path beside ``path`` (same suffix) renamed to ``path`` when the block ends.

    Creates the folder. When the block raises, ``path`` is left as it was and the temporary
    file is removed.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from mwnav.experiments.report import atomic_path
    >>> d = Path(tempfile.mkdtemp())
    >>> with atomic_path(d / "a.txt") as tmp:
    ...     _ = tmp.write_text("new")
    ...     (d / "a.txt").exists()
    False
    >>> (d / "a.txt").read_text(), sorted(p.name for p in d.iterdir())
    ('new', ['a.txt'])
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # Not mkstemp: its files are private (0600); this one gets the usual permissions.
    tmp = path.with_name(f".{path.stem}.{os.getpid()}-{secrets.token_hex(4)}{path.suffix}")
    try:
        yield tmp
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` to ``path`` through :func:`atomic_path`; returns the path."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def write_csv(path: str | os.PathLike[str], rows: Sequence[dict[str, Any]]) -> Path:
    """Write dictionaries with the same keys as a CSV file (the aggregate tables).

    Examples
    --------
    >>> import tempfile
    >>> from mwnav.experiments.report import write_csv
    >>> with tempfile.TemporaryDirectory() as d:
    ...     print(write_csv(f"{d}/t.csv", [{"n": 8, "acc": 100.0}]).read_text(), end="")
    n,acc
    8,100.0
    """
    path = Path(path)
    with atomic_path(path) as tmp, tmp.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]) if rows else [])
        writer.writeheader()
        writer.writerows(rows)
    return path


@contextmanager
def saved_figure(path: str | os.PathLike[str], *, figsize: tuple[float, float]) -> Iterator[Figure]:
    """A headless matplotlib figure, saved to ``path`` (atomically) when the block ends.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from mwnav.experiments.report import saved_figure
    >>> with tempfile.TemporaryDirectory() as d:
    ...     with saved_figure(f"{d}/f.png", figsize=(2, 2)) as fig:
    ...         _ = fig.subplots().plot([0, 1])
    ...     (Path(d) / "f.png").stat().st_size > 0
    True
    """
    from matplotlib.figure import Figure  # no pyplot: no GUI backend, no global figure list

    fig = Figure(figsize=figsize, layout="constrained")
    yield fig
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)


def plot_against_gamma(
    table: Sequence[dict], path: Path, *, solid: str, dotted: str, **axes: Any
) -> Path:
    """Column ``solid`` (with markers) and ``dotted`` against gamma, a colour per N.

    ``table`` has a row per ``waypoints`` (N) and ``gamma``; ``axes`` go to ``Axes.set``
    (labels, title, limits, scale).
    """
    with saved_figure(path, figsize=(6.5, 4.5)) as fig:
        ax = fig.subplots()
        for k, n in enumerate(sorted({r["waypoints"] for r in table})):
            rows = sorted((r for r in table if r["waypoints"] == n), key=lambda r: r["gamma"])
            g = [r["gamma"] for r in rows]
            ax.plot(g, [r[solid] for r in rows], "o-", color=f"C{k}", label=f"N = {n}")
            ax.plot(g, [r[dotted] for r in rows], ":", color=f"C{k}")
        ax.set(**axes)
        ax.legend()
    return path
