"""The ``mwnav`` dispatcher and the mission benchmark's table."""

import subprocess
import sys

from mwnav.cli.main import COMMANDS, main


def test_usage_lists_every_command(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    assert all(name in out for name in COMMANDS)


def test_unknown_command_exits_2_and_says_which(capsys):
    assert main(["fly"]) == 2
    assert "unknown command 'fly'" in capsys.readouterr().err
    assert main([]) == 2


def test_every_command_module_has_a_main():
    import importlib

    for module, _ in COMMANDS.values():
        assert callable(importlib.import_module(module).main), module


def test_bench_mission_prints_the_tally_and_the_time_split(capsys):
    assert main(["bench", "mission", "--worlds", "1", "--solvers", "rti"]) == 0
    out = capsys.readouterr().out
    assert "| rti | 1/1 | 0 |" in out  # world 0: success, no collision
    assert "MPC ms/tick" in out and "physics ms/tick" in out


def test_console_script_runs_as_a_module():
    done = subprocess.run(
        [sys.executable, "-m", "mwnav.cli", "--help"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 0 and "bench ordering" in done.stdout
