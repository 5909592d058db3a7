"""Time `mwnav grade` against otter-grader's `otter run` on the same two-case exercise.

Run from the repository root with mwnav's environment, and otter-grader installed in a venv of
its own (it is not a dependency of mwnav)::

    python3 -m venv /tmp/otter-venv
    /tmp/otter-venv/bin/pip install otter-grader ipykernel
    .venv/bin/python results/grading/compare_otter.py --otter /tmp/otter-venv --repeats 3

It writes lesson 00's exercise (``add``, two cases) in each tool's format into a temporary
folder, makes otter's autograder with ``otter assign``, then grades a wrong submission with each
tool in turn, ``--repeats`` times, and prints the wall-clock seconds per notebook (median, min,
max) and the install size of otter's venv. Both tools start a fresh process per notebook. Two
more rows split ``mwnav grade``: its child process alone (the cells run in IPython's shell) and,
for comparison, the same notebook run in a Jupyter kernel by nbclient (needs ``ipykernel``).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from importlib import metadata
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook, new_raw_cell

NBCLIENT = (
    "import sys, nbformat, nbclient; nb = nbformat.read(sys.argv[1], 4); "
    "nbclient.NotebookClient(nb, kernel_name='python3').execute()"
)
KERNEL = {"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}}


def mwnav_submission(path: Path) -> None:
    cells = [
        new_markdown_cell("# Lesson 00"),
        new_code_cell(
            "import math\nimport numpy as np\nimport mwnav\nfrom mwnav.course import check"
        ),
        new_code_cell('def add(a, b):\n    return a - b\n\nadd = check("00.add", add)'),
    ]
    nbformat.write(new_notebook(cells=cells, metadata=KERNEL), path)


def otter_master(path: Path) -> None:
    test = '""" # BEGIN TEST CONFIG\nfailure_message: {}\n""" # END TEST CONFIG\nassert {}'
    cells = [
        new_raw_cell("# ASSIGNMENT CONFIG\nname: lesson00\ngenerate: true\nrun_tests: false"),
        new_markdown_cell("# Lesson 00"),
        new_code_cell("import math\nimport numpy as np"),
        new_raw_cell("# BEGIN QUESTION\nname: add\npoints: 2"),
        new_markdown_cell("Write `add(a, b)`."),
        new_code_cell("def add(a, b):\n    # BEGIN SOLUTION\n    return a + b\n    # END SOLUTION"),
        new_raw_cell("# BEGIN TESTS"),
        new_code_cell(test.format("2 + 3 should be 5", "add(2, 3) == 5")),
        new_code_cell(
            test.format("-4 + 1.5 should be -2.5, check the signs", "add(-4, 1.5) == -2.5")
        ),
        new_raw_cell("# END TESTS"),
        new_raw_cell("# END QUESTION"),
    ]
    nbformat.write(new_notebook(cells=cells, metadata=KERNEL), path)


def timed(command: list[str], cwd: Path) -> float:
    start = time.perf_counter()
    subprocess.run(command, cwd=cwd, check=True, capture_output=True)
    return time.perf_counter() - start


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--otter", type=Path, required=True, help="the venv otter-grader is in")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    otter = args.otter / "bin" / "otter"
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        mwnav_submission(folder / "00_wrong.ipynb")
        otter_master(folder / "lesson00.ipynb")
        subprocess.run(
            [otter, "assign", "lesson00.ipynb", "dist"], cwd=folder, check=True, capture_output=True
        )
        student = nbformat.read(folder / "dist" / "student" / "lesson00.ipynb", 4)
        for cell in student.cells:
            if cell.cell_type == "code" and cell.source.startswith("def add"):
                cell.source = "def add(a, b):\n    return a - b"
        nbformat.write(student, folder / "otter_wrong.ipynb")
        autograder = next((folder / "dist" / "autograder").glob("*.zip"))
        (folder / "out").mkdir()
        mwnav = [sys.executable, "-m", "mwnav.cli.main", "grade", "00_wrong.ipynb", "--json"]
        run = [otter, "run", "-a", str(autograder), "-o", "out", "otter_wrong.ipynb"]
        # The alternative to mwnav's runner: the same notebook in a Jupyter kernel (nbclient).
        kernel = [sys.executable, "-c", NBCLIENT, "00_wrong.ipynb"]
        runner = [sys.executable, "-m", "mwnav.course.runner", "00_wrong.ipynb", "progress.jsonl"]
        commands = {"otter run": run, "mwnav grade": mwnav, "nbclient alone": kernel}
        commands["mwnav's runner alone"] = runner
        times: dict[str, list[float]] = {name: [] for name in commands}
        for _ in range(args.repeats):  # alternate, so all see the same load
            for name, command in commands.items():
                times[name].append(timed(command, folder))
    print("| tool | s per notebook: median (min-max) |")
    print("|---|---|")
    for name, values in times.items():
        if not values:
            continue
        print(f"| {name} | {statistics.median(values):.1f} ({min(values):.1f}-{max(values):.1f}) |")
    size = subprocess.run(["du", "-sm", str(args.otter)], capture_output=True, text=True)
    print(f"otter venv: {size.stdout.split()[0]} MB")
    extra = extra_packages(args.otter / "bin" / "python")
    total = sum(extra.values()) / 1e6
    biggest = ", ".join(f"{k} {v / 1e6:.1f} MB" for k, v in sorted(extra.items(), key=_size)[:3])
    print(f"into this environment otter adds {len(extra)} packages, {total:.0f} MB ({biggest})")
    return 0


def _size(item: tuple[str, int]) -> int:
    return -item[1]


def extra_packages(python: Path) -> dict[str, int]:
    """Bytes of each distribution in ``python``'s environment that this environment lacks."""
    script = (
        "import importlib.metadata as m, json, os\n"
        "out = {}\n"
        "for d in m.distributions():\n"
        "    files = [d.locate_file(f) for f in (d.files or [])]\n"
        "    out[d.metadata['Name'].lower().replace('_', '-')] = sum(\n"
        "        os.path.getsize(f) for f in files if os.path.isfile(f))\n"
        "print(json.dumps(out))"
    )
    theirs = json.loads(
        subprocess.run([python, "-c", script], capture_output=True, text=True, check=True).stdout
    )
    ours = {d.metadata["Name"].lower().replace("_", "-") for d in metadata.distributions()}
    return {name: size for name, size in theirs.items() if name not in ours}


if __name__ == "__main__":
    raise SystemExit(main())
