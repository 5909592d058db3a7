"""The command-line contract: exit 0 success, 1 no success, 2 bad input (one line), 3 internal.

Every bad value must be refused before any mission, task or benchmark starts: the functions that
would do the work are replaced by ones that fail the test, so a case that got past the checks
shows up as exit code 3 ("work started"), not 2.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from mwnav.cli.main import main


class WorkStarted(AssertionError):
    pass


def _no_work(*args, **kwargs):
    raise WorkStarted("the command started working on bad input")


@pytest.fixture
def no_work(monkeypatch):
    import mwnav.benchmarks.mpc
    import mwnav.experiments.command
    import mwnav.mission

    monkeypatch.setattr(mwnav.mission, "simulate", _no_work)
    monkeypatch.setattr(mwnav.experiments.command, "run_tasks", _no_work)
    monkeypatch.setattr(mwnav.benchmarks.mpc, "tracking_problems", _no_work)


def _world_file(tmp_path: Path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


VALID = {
    "size": 5,
    "start": [0, 0],
    "goal": [4, 4],
    "waypoints": [[1, 1]],
    "obstacles": [[2, 2]],
}

# (argv, the words the one line must contain); "{tmp}" is a fresh folder, "{file}" a file in it.
CASES = [
    (["run", "--gamma", "nan"], ["--gamma", "'nan'", "finite real number >= 1"]),
    (["run", "--gamma", "inf", "--method", "exact"], ["--gamma", "'inf'"]),
    (["run", "--gamma", "0"], ["--gamma", "'0'", ">= 1"]),
    (["run", "--seed", "-5"], ["--seed", "'-5'", "from 0"]),
    (["run", "--seed", "1.5"], ["--seed", "'1.5'", "an int from 0"]),
    (["run", "--seed", "9" * 5000], ["--seed", "an int", "5002 characters"]),
    (["run", "--max-time", "0"], ["--max-time", "'0'", "in (0, 3600]"]),
    (["run", "--max-time", "-1"], ["--max-time", "'-1'"]),
    (["run", "--max-time", "nan"], ["--max-time", "'nan'"]),
    (["run", "--max-time", "1e400"], ["--max-time", "'1e400'"]),
    (["run", "--solver", "nope"], ["--solver", "'nope'", "ipopt"]),
    (["run", "--method", "nope"], ["--method", "'nope'", "exact"]),
    (["run", "--noise", "loud"], ["--noise", "'loud'", "realistic"]),
    (["run", "--size", "1000000"], ["--size", "'1000000'", "2 to 200"]),
    (["run", "--size", "1" + "0" * 18], ["--size", "2 to 200"]),
    (["run", "--size", "1" + "0" * 400], ["--size", "2 to 200"]),
    (["run", "--size", "3", "--waypoints", "8"], ["--size 3", "9 cells", "8 waypoints"]),
    (["run", "--obstacles", "9-3"], ["--obstacles", "LO <= HI"]),
    (["run", "--obstacles", "many"], ["--obstacles", "'many'"]),
    (["run", "--size", "4", "--obstacles", "14"], ["--size 4", "16 cells", "14 obstacles"]),
    (["run", "--waypoints", "21"], ["--waypoints", "'21'", "0 to 20"]),
    (["run", "--method", "best_cost", "--waypoints", "12"], ["best_cost", "at most 11"]),
    (["run", "--png", "x.badext"], ["--png", "'x.badext'", ".png or .pdf or .svg"]),
    (["run", "--png", "/proc/x.png"], ["--png", "cannot create a file in '/proc'", "No such"]),
    (["run", "--json", ""], ["--json", "empty path"]),
    (["run", "--json", "{tmp}"], ["--json", "is a directory"]),
    (["run", "--json", "{file}/x.json"], ["--json", "is a file, not a folder"]),
    (["run", "--json", "x.txt"], ["--json", "'x.txt'", ".json"]),
    (["run", "--html", "x.htm"], ["--html", ".html"]),
    (["run", "--world", "{tmp}/missing.json"], ["--world", "does not exist"]),
    (["run", "--world", "{tmp}/deep.json"], ["--world", "nests 100000 brackets deep"]),
    (["run", "--world", "{tmp}/long_cell.json"], ["--world", "cell_size", "(400 chars)"]),
    (["run", "--world", "{tmp}/long_size.json"], ["--world", "size must be an int", "(5000"]),
    (["run", "--world", "{tmp}/huge.json"], ["--world", "size must be an int", "10000000"]),
    (["run", "--world", "{tmp}/tiny_cells.json"], ["--world", "cell_size", "5e-324"]),
    (["run", "--world", "{tmp}/vast_cells.json"], ["--world", "cell_size", "1e+300"]),
    (["run", "--world", "{tmp}/narrow.json"], ["--world", "cell_size 0.5 m", "diameter 0.54"]),
    (["run", "--world", "{tmp}/deep.json", "--size", "5"], ["--size", "not with --world"]),
    (["run", "--nope"], ["unrecognized arguments: --nope"]),
    (["bench", "mission", "--worlds", "0"], ["--worlds", "'0'"]),
    (["bench", "mission", "--solvers", "nope"], ["--solvers", "'nope'"]),
    (["bench", "mpc", "--horizons", "0"], ["--horizons", "'0'"]),
    (["bench", "mpc", "--ticks", "nan"], ["--ticks", "'nan'"]),
    (["bench", "mpc", "--repeats", "-1"], ["--repeats", "'-1'"]),
    (["bench", "ordering", "--repeats", "x"], ["--repeats", "'x'"]),
    (["bench", "soak", "--worlds", "x"], ["--worlds", "'x'"]),
    (["bench", "soak", "--jobs", "99999"], ["--jobs", "'99999'", "from 1 to"]),
    (["bench", "soak", "--out", "{file}"], ["--out", "is a file, not a folder"]),
    (["bench", "soak", "--out", "/proc/foo"], ["--out", "cannot create the folder", "No such"]),
    (["bench", "soak", "--out", ""], ["--out", "empty path"]),
    (["table2", "--out", ""], ["--out", "empty path"]),
    (["run", "--json", "{tmp}/" + "x" * 300 + ".json"], ["--json", "305 bytes", "at most 255"]),
    (["table1", "--out", "{tmp}/" + "d" * 256], ["--out", "256 bytes", "at most 255"]),
    (["table1", "--worlds", "0"], ["--worlds", "'0'"]),
    (["table1", "--max-time", "nan"], ["--max-time", "'nan'"]),
    (["table1", "--method", "nope"], ["--method", "'nope'"]),
    (["table1", "--jobs", "0"], ["--jobs", "'0'"]),
    (["table1", "--out", "{file}"], ["--out", "is a file, not a folder"]),
    (["table1", "--out", "/proc/mwnav"], ["--out", "cannot create the folder '/proc/mwnav'"]),
    (["table2", "--gamma", "inf"], ["--gamma", "'inf'"]),
    (["table2", "--seed", "-1"], ["--seed", "'-1'"]),
    (["fig6", "--gammas", "2", "nan"], ["--gammas", "'nan'"]),
    (["fig6", "--waypoints", "2"], ["--waypoints", "'2'", "3 to 20"]),
    (["fig7", "--repeats", "0"], ["--repeats", "'0'"]),
    (["fig7", "--gammas", "0.5"], ["--gammas", "'0.5'"]),
    (["fly"], ["unknown command 'fly'"]),
]


def _prepare(tmp_path: Path, argv: list[str]) -> list[str]:
    (tmp_path / "a_file").write_text("")
    worlds = {
        "deep.json": "[" * 100000 + "]" * 100000,
        "long_cell.json": json.dumps(VALID)[:-1] + ', "cell_size": ' + "9" * 400 + "}",
        "long_size.json": json.dumps({**VALID, "size": 0})[:-1].replace(
            '"size": 0', '"size": ' + "9" * 5000
        )
        + "}",
        "huge.json": json.dumps({**VALID, "size": 10**7}),
        "tiny_cells.json": json.dumps({**VALID, "cell_size": 5e-324}),
        "vast_cells.json": json.dumps({**VALID, "cell_size": 1e300}),
        "narrow.json": json.dumps({**VALID, "cell_size": 0.5}),
    }
    for name, text in worlds.items():
        _world_file(tmp_path, name, text)
    return [
        a.replace("{tmp}", str(tmp_path)).replace("{file}", str(tmp_path / "a_file")) for a in argv
    ]


@pytest.mark.parametrize(("argv", "words"), CASES, ids=[" ".join(c[0])[:60] for c in CASES])
def test_bad_input_exits_2_with_one_line_before_any_work(argv, words, tmp_path, capsys, no_work):
    code = main(_prepare(tmp_path, argv))
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert code == 2, captured.err
    assert len(lines) == 1, captured.err
    assert "Traceback" not in captured.err + captured.out
    assert lines[0].startswith("mwnav"), lines[0]
    for word in words:
        assert word in lines[0], (word, lines[0])


def _fake_result(success: bool) -> SimpleNamespace:
    metrics = SimpleNamespace(success=success, table=lambda: "success  " + str(success))
    return SimpleNamespace(metrics=metrics, events=[], to_json=lambda: "{}")


@pytest.mark.parametrize(("success", "code"), [(True, 0), (False, 1)])
def test_run_exit_code_is_the_missions_success(success, code, monkeypatch, capsys, tmp_path):
    import mwnav.mission

    seen = {}

    def fake(world, **kwargs):
        seen.update(kwargs, world=world)
        return _fake_result(success)

    monkeypatch.setattr(mwnav.mission, "simulate", fake)
    out = tmp_path / "new" / "folder" / "m.json"
    assert main(["run", "--quiet", "--size", "6", "--waypoints", "3", "--json", str(out)]) == code
    assert out.read_text() == "{}"  # --json creates its folder like --png does
    assert [p.name for p in out.parent.iterdir()] == ["m.json"]  # written whole, then renamed
    assert seen["world"].size == 6 and len(seen["world"].waypoints) == 3
    assert seen["method"] == "auto" and seen["gamma"] == 2.0 and seen["max_time"] is None
    assert capsys.readouterr().err == ""


def test_noise_and_paper_flags_reach_the_mission(monkeypatch):
    import mwnav.mission
    from mwnav.mission import MissionConfig

    if not hasattr(MissionConfig, "paper"):
        pytest.skip("MissionConfig.paper() is not in this tree yet")
    from mwnav.sim import noise_preset

    seen = {}
    monkeypatch.setattr(
        mwnav.mission, "simulate", lambda world, **kw: seen.update(kw) or _fake_result(True)
    )
    assert main(["run", "--quiet", "--noise", "realistic", "--paper"]) == 0
    assert seen["config"] == MissionConfig.paper(sim=noise_preset("realistic"))
    assert seen["method"] == "probabilistic" and seen["gamma"] == 2.0
    assert main(["run", "--quiet", "--paper", "--method", "greedy"]) == 0
    assert seen["method"] == "greedy"  # an explicit --method wins over --paper's


@pytest.mark.parametrize("where", ["before", "after"])
def test_internal_error_is_one_line_exit_3_traceback_only_with_debug(where, monkeypatch, capsys):
    import mwnav.mission

    def broken(*args, **kwargs):
        raise RuntimeError("deep inside\nsecond line")

    monkeypatch.setattr(mwnav.mission, "simulate", broken)
    assert main(["run", "--quiet"]) == 3
    err = capsys.readouterr().err
    assert err.splitlines() == [
        "mwnav run: internal error: RuntimeError: deep inside; rerun with mwnav --debug for the "
        "traceback"
    ]
    argv = ["--debug", "run", "--quiet"] if where == "before" else ["run", "--quiet", "--debug"]
    assert main(argv) == 3
    err = capsys.readouterr().err
    assert "Traceback (most recent call last)" in err and "RuntimeError: deep inside" in err


def test_help_documents_the_exit_codes(capsys):
    assert main(["run", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "exit codes: 0 success; 1 finished without success" in out
    assert "2 bad input or usage" in out and "3 internal error" in out


def test_argparse_stays_itself_after_a_command():
    import argparse

    before = argparse.ArgumentParser.error
    main(["bench", "mpc", "--ticks", "nan"])
    assert argparse.ArgumentParser.error is before


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["run", "--gamma", "nan"], ["--gamma", "'nan'"]),
        (["run", "--json", "/proc/mwnav/x.json"], ["--json", "cannot create the folder"]),
        (["--debug", "table2", "--waypoints", "1"], ["--waypoints", "'1'"]),
    ],
)
def test_through_a_process(argv, words):
    done = subprocess.run(
        [sys.executable, "-m", "mwnav.cli", *argv], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 2, done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    assert all(w in lines[0] for w in words), lines[0]


def test_run_offers_exactly_the_noise_presets():
    from mwnav.cli.run import NOISE_NAMES
    from mwnav.sim import NOISE_PRESETS

    assert NOISE_NAMES == NOISE_PRESETS


# Every command and sub-command `mwnav --help` lists, with a bad number and (where it writes or
# reads one) a bad path: "{file}" is an existing file, so "{file}/x" cannot be created.
EVERY_COMMAND = {
    "run": (["--seed", "-1"], ["--json", "{file}/x.json"]),
    "bench ordering": (["--seed", "-1"], None),
    "bench mpc": (["--ticks", "0"], None),
    "bench mission": (["--seed", "-1"], None),
    "bench soak": (["--jobs", "99999"], ["--out", "{file}"]),
    "bench compare": (["{tmp}", "{tmp}", "--worlds", "0"], ["{tmp}/none", "{tmp}/none"]),
    "bench irsim": (["--seed", "-1"], None),
    "bench consistency": (["--first-seed", "-1"], None),
    "bench narrow": (["--seeds", "0"], None),
    "table1": (["--seed", "-1"], ["--out", "{file}"]),
    "table2": (["--seed", "-1"], ["--out", "{file}/x"]),
    "fig6": (["--seed", "-1"], ["--out", "{file}"]),
    "fig7": (["--seed", "-1"], ["--out", "{file}"]),
    "grade": (["{tmp}", "--timeout", "0"], ["{tmp}/missing.ipynb"]),
}


def test_every_command_listed_by_help_is_covered(capsys):
    assert main(["--help"]) == 0
    lines = capsys.readouterr().out.splitlines()
    listed = [line[2:].split("  ")[0].strip() for line in lines if line.startswith("  ")]
    assert listed == list(EVERY_COMMAND)


@pytest.mark.parametrize("kind", ["number", "path"])
@pytest.mark.parametrize("name", list(EVERY_COMMAND))
def test_every_command_refuses_a_bad_number_and_a_bad_path(name, kind, tmp_path, capsys, no_work):
    argv = EVERY_COMMAND[name][kind == "path"]
    if argv is None:
        pytest.skip(f"mwnav {name} takes no path")
    code = main([*name.split(), *_prepare(tmp_path, argv)])
    captured = capsys.readouterr()
    assert code == 2, captured.err
    assert len(captured.err.splitlines()) == 1 and "Traceback" not in captured.err, captured.err
    assert captured.err.startswith(f"mwnav {name}"), captured.err


HEAVY = ("casadi", "pymunk", "networkx", "scipy", "mwnav.experiments.runner")
# What a command's --help or usage error still loads, and why: the --solver choices are
# mwnav.mpc.config's SOLVERS, and that module is the MPC's (CasADi); these commands build their
# parsers in modules that import their work. Nothing else may load before the input is checked.
STILL_LOADS = {
    ("bench irsim", "--help"): {"pymunk"},  # it times pymunk beside ir-sim
    ("bench irsim", "--bogus-flag"): {"pymunk"},
}
# Modules of these commands import the experiments' runner (numpy and the standard library; no
# worker starts); run, bench soak and grade must not even load it before the input is checked.
RUNNER_AT_IMPORT = {
    "bench mission", "bench compare", "bench irsim", "table1", "table2", "fig6", "fig7",
}  # fmt: skip
USAGE_ERRORS = [
    ["bench", "soak", "--jobs", "x"],
    ["bench", "soak", "--faults", "bogus"],
    ["bench", "soak", "--noise", "loud"],
    ["run", "--seed", "-1"],
    ["run", "--json", "x.txt"],
    ["run", "--noise", "loud"],
    ["run", "--fault", "loud"],
    ["run", "--size", "1"],
    ["run", "--method", "x"],
    ["run", "--solver", "x"],
    ["grade", "--bogus-flag"],
    *([*name.split(), flag] for name in EVERY_COMMAND for flag in ("--help", "--bogus-flag")),
]


def _loaded_by(argv: list[str]) -> tuple[int, list[str]]:
    """The exit code of ``mwnav ARGV`` in a fresh interpreter, and which of HEAVY it loaded."""
    code = (
        "import contextlib, io, json, sys\nfrom mwnav.cli.main import main\n"
        "with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):"
        f"\n    code = main({argv!r})\n"
        f"print(json.dumps([code, [m for m in {HEAVY!r} if m in sys.modules]]))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    code, loaded = json.loads(done.stdout.splitlines()[-1])
    return code, loaded


@pytest.mark.parametrize("argv", USAGE_ERRORS, ids=" ".join)
def test_help_and_usage_errors_answer_before_the_heavy_imports(argv):
    # --help and a bad flag, number, name or path must not wait for CasADi, pymunk, networkx,
    # scipy or the runner (mwnav --help and usage errors within 0.5 s).
    name = " ".join(argv[:2]) if " ".join(argv[:2]) in EVERY_COMMAND else argv[0]
    code, loaded = _loaded_by(argv)
    assert code == (0 if argv[-1] == "--help" else 2)
    flag = next(a for a in argv[len(name.split()) :] if a.startswith("--"))
    allowed = STILL_LOADS.get((name, flag), set())
    allowed |= {"mwnav.experiments.runner"} if name in RUNNER_AT_IMPORT else set()
    assert set(loaded) <= allowed, loaded


def test_the_first_unknown_flag_is_named_before_a_missing_argument(capsys):
    assert main(["grade", "--bogus-flag"]) == 2
    err = capsys.readouterr().err
    assert err == (
        "mwnav grade: error: unrecognized arguments: --bogus-flag (see mwnav grade --help)\n"
    )
    assert main(["grade"]) == 2  # nothing unknown: the missing path is the problem
    assert "required: path" in capsys.readouterr().err


def test_no_command_is_one_line(capsys):
    assert main([]) == 2
    assert capsys.readouterr().err == "mwnav: error: which command? see mwnav --help\n"


@pytest.mark.parametrize("package", ["mwnav", "mwnav.cli"])
def test_python_dash_m_is_the_command(package):
    done = subprocess.run(
        [sys.executable, "-m", package, "grade", "--bogus-flag"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 2, done.stderr
    assert done.stderr.startswith("mwnav grade: error: unrecognized arguments: --bogus-flag")


def _interrupt(
    argv: list[str], delay: float, cwd: Path, *, test_mode: bool = False
) -> subprocess.CompletedProcess:
    import os
    import signal
    import time

    # Paper-size runs unless test_mode: time for the interrupt to land in the middle.
    env = {k: v for k, v in os.environ.items() if test_mode or k != "MWNAV_TEST_MODE"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "mwnav.cli", *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=cwd,
        env=env,
    )
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


@pytest.mark.parametrize("delay", [1.0, 2.5])
def test_ctrl_c_during_run_exits_130_with_one_line_and_no_output(delay, tmp_path):
    # A 16 x 16 world: about 4.5 s on a quiet machine, so both delays find the mission running.
    argv = [
        "run",
        "--quiet",
        "--size",
        "16",
        "--waypoints",
        "16",
        "--json",
        "m.json",
        "--png",
        "m.png",
    ]
    done = _interrupt(argv, delay, tmp_path)
    assert done.returncode == 130, done.stderr
    assert done.stderr.splitlines() == ["mwnav run: interrupted"], done.stderr
    # Whatever the interrupt found finished is whole; nothing else is there, not half of it.
    left = {p.name for p in tmp_path.iterdir()}
    assert left <= {"m.json", "m.png"}, left
    if "m.json" in left:
        json.loads((tmp_path / "m.json").read_text())
    if "m.png" in left:
        assert (tmp_path / "m.png").read_bytes()[-8:] == b"IEND\xaeB`\x82"  # PNG's last chunk


@pytest.mark.parametrize("delay", [1.0, 3.0])
def test_ctrl_c_during_a_soak_exits_130_with_one_line_and_whole_records(delay, tmp_path):
    import csv

    # Enough missions that the interrupt finds the soak running on a fast machine too.
    argv = ["bench", "soak", "--worlds", "12", "--jobs", "1", "--noise", "harsh", "--out", "s"]
    done = _interrupt(argv, delay, tmp_path)
    assert done.returncode == 130, (done.returncode, done.stderr)
    assert done.stderr.splitlines()[-1:] == ["mwnav bench soak: interrupted"], done.stderr
    assert "Traceback" not in done.stderr, done.stderr
    for path in tmp_path.rglob("*"):
        assert "partial" not in path.name, path
        if path.suffix == ".csv":
            rows = list(csv.reader(path.open()))
            assert all(len(row) == len(rows[0]) for row in rows), path


# The console script, as pip writes it, with Ctrl-C pressed at a chosen moment: while a module
# loads (an import hook sends SIGINT when the module is asked for), or after the command is done
# (an exit function sends it; it runs before mwnav's own, registered first).
_CONSOLE_SCRIPT = """
import atexit, importlib.abc, os, signal, sys, time

def ctrl_c():
    os.kill(os.getpid(), signal.SIGINT)
    time.sleep(1)  # the handler runs at the next bytecode

class CtrlCWhenImported(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name == {module!r}:
            ctrl_c()

sys.meta_path.insert(0, CtrlCWhenImported())
sys.argv[0] = os.path.join(os.path.dirname(sys.executable), "mwnav")
from mwnav.cli import main
if {at_exit!r}:
    atexit.register(ctrl_c)
sys.exit(main())
"""


def _console_script(argv, cwd, *, module: str = "", at_exit: bool = False):
    code = _CONSOLE_SCRIPT.format(module=module, at_exit=at_exit)
    return subprocess.run(
        [sys.executable, "-c", code, *argv], capture_output=True, text=True, timeout=120, cwd=cwd
    )


@pytest.mark.parametrize("module", ["mwnav.checks", "mwnav.arguments", "mwnav.cli.main"])
def test_ctrl_c_while_mwnav_loads_exits_130_with_one_line(module, tmp_path):
    done = _console_script(["run", "--json", "m.json"], tmp_path, module=module)
    assert done.returncode == 130, done.stderr
    assert done.stderr == "mwnav: interrupted\n"
    assert done.stdout == "" and not list(tmp_path.iterdir())


def test_ctrl_c_after_the_last_output_exits_130_with_one_line(tmp_path):
    done = _console_script(["run", "--json", "m.json"], tmp_path, at_exit=True)
    assert done.returncode == 130, done.stderr
    assert done.stderr == "mwnav run: interrupted\n"
    assert done.stdout.splitlines()[-1] == "wrote m.json"  # the output, whole
    assert "success" in json.loads((tmp_path / "m.json").read_text())["metrics"]


def test_without_ctrl_c_the_console_script_keeps_its_exit_code(tmp_path):
    done = _console_script(["grade", "--bogus-flag"], tmp_path)
    assert (done.returncode, len(done.stderr.splitlines())) == (2, 1), done.stderr


@pytest.mark.parametrize("delay", [0.3, 0.6, 1.2, 2.0, 4.0])
def test_ctrl_c_at_any_moment_is_one_line_and_130_or_a_whole_run(delay, tmp_path):
    # Real signals from outside at several moments, from loading to after the end (a test-mode
    # run takes about 3 s): exit 130 and one line, or, if the run had already ended, its exit 0.
    done = _interrupt(["run", "--json", "m.json"], delay, tmp_path, test_mode=True)
    assert done.returncode in (0, 130), (done.returncode, done.stderr)
    if done.returncode == 130:
        assert done.stderr.splitlines() == ["mwnav run: interrupted"], done.stderr
    else:
        assert done.stderr == "" and done.stdout.splitlines()[-1] == "wrote m.json"
    if (tmp_path / "m.json").exists():
        json.loads((tmp_path / "m.json").read_text())


def test_an_error_raised_while_ctrl_c_is_handled_is_the_interrupt(monkeypatch, capsys):
    # matplotlib interrupted inside savefig: its clean-up raises ValueError("Invalid bounding
    # box") with the KeyboardInterrupt as context. The run was interrupted: 130, not 3.
    import mwnav.cli.run as run

    def interrupted_in_a_library(argv):
        try:
            raise KeyboardInterrupt
        finally:
            raise ValueError("Invalid bounding box")  # noqa: B012

    monkeypatch.setattr(run, "main", interrupted_in_a_library)
    assert main(["run", "--quiet"]) == 130
    assert capsys.readouterr().err.splitlines() == ["mwnav run: interrupted"]
