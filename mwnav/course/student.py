"""The student notebooks: each solution block replaced by a stub, everything else unchanged.

The instructor's notebooks (``notebooks/*.ipynb``) hold each exercise's solution between a line
``# BEGIN SOLUTION`` and a line ``# END SOLUTION`` inside the body of the function the student
writes. :func:`solution_blocks` finds those blocks (and refuses malformed ones);
:func:`student_source` replaces each by one line at the block's indentation::

    raise NotImplementedError("Exercise 02.tour_cost: write your code here")

which the check reports as "not done yet". :func:`write_student` does that for every notebook of
a folder, strips the outputs and leaves every other cell as it was (``make student``)::

    python -m mwnav.course.student notebooks build/student

Examples
--------
>>> cell = '''def add(a, b):
...     # BEGIN SOLUTION
...     return a + b
...     # END SOLUTION
...
... add = check("00.add", add)'''
>>> solution_blocks(cell)
[(1, 3)]
>>> print(student_source(cell))
def add(a, b):
    raise NotImplementedError("Exercise 00.add: write your code here")
<BLANKLINE>
add = check("00.add", add)
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

__all__ = [
    "MarkerError",
    "exercise_id_of",
    "solution_blocks",
    "student_notebook",
    "student_source",
    "write_student",
]

BEGIN = "# BEGIN SOLUTION"
END = "# END SOLUTION"
# Any line that mentions a marker, well formed or not: a near miss ("#BEGIN SOLUTION", lower case,
# trailing words) is refused rather than left in the student's copy with the solution after it.
_MENTION = re.compile(r"\b(BEGIN|END)\s+SOLUTION\b", re.IGNORECASE)
_CHECK_ID = re.compile(r"""\bcheck\(\s*["'](\d\d\.[a-z][a-z0-9_]*)["']""")


class MarkerError(ValueError):
    """A ``# BEGIN SOLUTION`` / ``# END SOLUTION`` pair that is missing, nested or misplaced."""


def _indent(line: str) -> str:
    return line[: len(line) - len(line.lstrip())]


def _function_spans(source: str, where: str) -> list[tuple[int, int, int]]:
    """``(line after the def, its last statement's line, def column)`` of every function.

    Lines are 0-based.
    """
    try:
        tree = ast.parse(source)
    except SyntaxError as err:
        raise MarkerError(
            f"{where}: the cell holds solution markers but is not valid Python "
            f"(line {err.lineno}: {err.msg}); an exercise cell must parse on its own"
        ) from None
    return [
        (node.lineno, (node.end_lineno or node.lineno) - 1, node.col_offset)
        for node in ast.walk(tree)
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)
    ]


def solution_blocks(source: str, *, where: str = "cell") -> list[tuple[int, int]]:
    """The solution blocks of a cell: ``(begin, end)`` 0-based line numbers of the two markers.

    A block is a line ``# BEGIN SOLUTION`` and the next line ``# END SOLUTION`` at the same
    indentation, both inside the body of one function (the student's answer is that function).

    Parameters
    ----------
    source : str
        The cell's source.
    where : str, keyword-only
        How error messages name the cell, e.g. ``"notebooks/02_x.ipynb, cell 7"``.

    Raises
    ------
    MarkerError
        A BEGIN without its END (or the reverse), nested blocks, markers at different
        indentation, a block outside a function body, a misspelt marker, or an empty block.

    Examples
    --------
    >>> solution_blocks("x = 1")
    []
    >>> solution_blocks("# BEGIN SOLUTION\\nx = 1\\n# END SOLUTION")
    Traceback (most recent call last):
    ...
    mwnav.course.student.MarkerError: cell, line 1: the solution block is not inside a function ...
    """
    lines = source.splitlines()
    blocks: list[tuple[int, int]] = []
    begin: int | None = None
    for number, line in enumerate(lines):
        text = line.strip()
        if not _MENTION.search(text):
            continue
        at = f"{where}, line {number + 1}"
        if text not in (BEGIN, END):
            raise MarkerError(
                f"{at}: {text!r} is not a marker; write the line exactly {BEGIN!r} or {END!r}"
            )
        if text == BEGIN:
            if begin is not None:
                raise MarkerError(
                    f"{at}: {BEGIN!r} inside the block opened at line {begin + 1}; "
                    f"blocks do not nest, close it with {END!r} first"
                )
            begin = number
        else:
            if begin is None:
                raise MarkerError(f"{at}: {END!r} without a {BEGIN!r} before it")
            if _indent(line) != _indent(lines[begin]):
                raise MarkerError(
                    f"{at}: {END!r} is not at the indentation of the {BEGIN!r} of line "
                    f"{begin + 1}; put both at the indentation of the solution code"
                )
            if not any(s.strip() and not s.strip().startswith("#") for s in lines[begin:number]):
                raise MarkerError(f"{at}: the solution block opened at line {begin + 1} is empty")
            blocks.append((begin, number))
            begin = None
    if begin is not None:
        raise MarkerError(f"{where}, line {begin + 1}: {BEGIN!r} without an {END!r} after it")
    if blocks:
        spans = _function_spans(source, where)
        for first, last in blocks:
            column = len(_indent(lines[first]))
            # The END marker may follow the function's last statement (comments are not in the
            # syntax tree): only blank and comment lines may lie between them.
            inside = any(
                lo <= first
                and column > col
                and all(not s.strip() or s.strip().startswith("#") for s in lines[hi + 1 : last])
                for lo, hi, col in spans
            )
            if not inside:
                raise MarkerError(
                    f"{where}, line {first + 1}: the solution block is not inside a function "
                    "body; put it in the body of the function the student writes"
                )
    return blocks


def exercise_id_of(source: str) -> str | None:
    """The exercise id of the cell's ``check("NN.id", ...)`` call, or None.

    Examples
    --------
    >>> exercise_id_of('tour_cost = check("02.tour_cost", tour_cost)')
    '02.tour_cost'
    """
    found = _CHECK_ID.search(source)
    return found.group(1) if found else None


def student_source(source: str, *, where: str = "cell") -> str:
    """The cell with every solution block (markers included) replaced by a one-line stub.

    A cell without markers comes back unchanged, character for character.
    """
    blocks = solution_blocks(source, where=where)
    if not blocks:
        return source
    lines = source.splitlines(keepends=True)
    name = exercise_id_of(source)
    label = f"Exercise {name}" if name else "Exercise"
    for first, last in reversed(blocks):
        ending = "\n" if lines[last].endswith("\n") else ""
        stub = f'{_indent(lines[first])}raise NotImplementedError("{label}: write your code here")'
        lines[first : last + 1] = [stub + ending]
    return "".join(lines)


def student_notebook(notebook, *, name: str = "notebook"):  # nbformat.NotebookNode in and out
    """A copy of ``notebook`` with stubs for solutions and no outputs; other cells untouched."""
    import copy

    student = copy.deepcopy(notebook)
    for index, cell in enumerate(student.cells):
        if cell.cell_type != "code":
            continue
        cell.source = student_source(cell.source, where=f"{name}, cell {index}")
        cell.outputs = []
        cell.execution_count = None
    return student


def write_student(source_dir: Path | str, out_dir: Path | str) -> list[Path]:
    """Write the student version of every ``*.ipynb`` of ``source_dir`` into ``out_dir``.

    Every notebook is checked before any is written, so a malformed marker leaves ``out_dir``
    as it was. Returns the paths written, in name order.
    """
    import nbformat

    source_dir, out_dir = Path(source_dir), Path(out_dir)
    paths = sorted(source_dir.glob("*.ipynb"))
    if not paths:
        raise FileNotFoundError(f"{source_dir}: no *.ipynb notebooks to make student versions of")
    built = []
    for path in paths:
        notebook = nbformat.read(path, as_version=4)
        built.append((path.name, student_notebook(notebook, name=str(path))))
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name, notebook in built:
        target = out_dir / name
        nbformat.write(notebook, target)
        written.append(target)
    return written


def main(argv: list[str] | None = None) -> int:
    """``python -m mwnav.course.student [SOURCE_DIR] [OUT_DIR]``: exit 0, or 2 with one line."""
    from mwnav.arguments import command_parser

    parser = command_parser(
        "course.student", "Write the student notebooks: solution blocks replaced by stubs."
    )
    parser.prog = "python -m mwnav.course.student"
    parser.add_argument("source", nargs="?", default="notebooks", type=Path)
    parser.add_argument("out", nargs="?", default="build/student", type=Path)
    args = parser.parse_args(argv)
    try:
        written = write_student(args.source, args.out)
    except (MarkerError, FileNotFoundError, OSError, ValueError) as err:
        print(f"{parser.prog}: error: {err}", file=sys.stderr)
        return 2
    print(f"wrote {len(written)} student notebooks to {args.out}/")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
