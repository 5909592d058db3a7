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


@pytest.mark.parametrize(
    "argv",
    [["bench", "soak", "--jobs", "x"], ["run", "--seed", "-1"], ["run", "--json", "x.txt"]],
)
def test_usage_errors_answer_before_the_heavy_imports(argv):
    # A bad number or path must not wait for CasADi, pymunk, networkx or the runner to load.
    code = (
        f"import sys; from mwnav.cli.main import main; code = main({argv!r}); heavy = [m for m "
        "in ('casadi', 'pymunk', 'networkx', 'scipy', 'mwnav.experiments.runner') if m in "
        "sys.modules]; print(code, heavy)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.stdout.split("\n")[0] == "2 []", done.stdout + done.stderr


def _interrupt(argv: list[str], delay: float, cwd: Path) -> subprocess.CompletedProcess:
    import os
    import signal
    import time

    env = {k: v for k, v in os.environ.items() if k != "MWNAV_TEST_MODE"}  # paper-size runs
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
    done = _interrupt(["run", "--quiet", "--json", "m.json", "--png", "m.png"], delay, tmp_path)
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

    argv = ["bench", "soak", "--worlds", "2", "--jobs", "1", "--noise", "harsh", "--out", "s"]
    done = _interrupt(argv, delay, tmp_path)
    assert done.returncode == 130, done.stderr
    assert done.stderr.splitlines()[-1:] == ["mwnav bench soak: interrupted"], done.stderr
    assert "Traceback" not in done.stderr, done.stderr
    for path in tmp_path.rglob("*"):
        assert "partial" not in path.name, path
        if path.suffix == ".csv":
            rows = list(csv.reader(path.open()))
            assert all(len(row) == len(rows[0]) for row in rows), path
