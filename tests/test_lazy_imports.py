"""``import mwnav`` and ``mwnav --help`` stay light: the heavy libraries load on first use."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = ("casadi", "pymunk", "networkx", "scipy", "matplotlib")

_PROBE = """
import json, sys
{code}
print(json.dumps(sorted(m for m in {heavy} if m in sys.modules)))
"""


def _loaded_after(code: str) -> list[str]:
    probe = _PROBE.format(code=code, heavy=HEAVY)
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize(
    "code",
    [
        "import mwnav",
        "from mwnav.cli.main import main\nimport contextlib, io\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n    assert main(['--help']) == 0",
    ],
    ids=["import mwnav", "mwnav --help"],
)
def test_no_heavy_library_is_imported(code):
    assert _loaded_after(code) == []


def test_the_re_exported_names_and_subpackages_load_on_first_use():
    import mwnav

    assert set(mwnav.__all__) <= set(dir(mwnav))
    assert _loaded_after("import mwnav\nmwnav.MPCConfig") == []  # settings need no solver
    assert _loaded_after("import mwnav\nmwnav.MPC") == ["casadi"]
    assert mwnav.MPC.__module__ == "mwnav.mpc.controller"
    assert mwnav.sim.Simulator.__name__ == "Simulator"  # a subpackage, on first use
    assert mwnav.mpc.MPCConfig is mwnav.MPCConfig
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        mwnav.not_a_name  # noqa: B018


LAZY_PACKAGES = ["sim", "mpc", "world", "reference", "mapping", "navigation", "mission"]
LAZY_PACKAGES += ["estimation", "experiments"]


@pytest.mark.parametrize(
    "code",
    [
        "from mwnav.sim import NOISE_PRESETS, FAULT_PRESETS",
        "import mwnav.sim.noise, mwnav.sim.faults",
        "from mwnav.world.generate import MAX_SIZE",
        *(f"import mwnav.{name}" for name in LAZY_PACKAGES),
    ],
)
def test_subpackages_and_the_owned_names_load_nothing_heavy(code):
    assert _loaded_after(code) == []


@pytest.mark.parametrize("name", LAZY_PACKAGES)
def test_every_name_a_lazy_subpackage_lists_is_there(name):
    import importlib

    package = importlib.import_module(f"mwnav.{name}")
    for attribute in package.__all__:
        assert getattr(package, attribute) is not None, attribute
    assert set(package.__all__) <= set(dir(package))
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        package.not_a_name  # noqa: B018
