"""The shape of the package: which package may import which, no cycles, no private name shared.

The pipeline reads bottom-up: the typed boundary (``interfaces``, ``events``, ``robot``) under
everything; the world, the reference paths, the estimator, the ordering, the MPC and the known map
on top of it; the navigator over those; the mission joins the navigator to the simulator; the
plots, experiments, benchmarks and course sit on top, and the command line over all of them (it
dispatches to each). Each package may import only the packages listed for it, so the robot's side
can never reach the simulator's ground truth. A module named in a string (``importlib`` by name,
as the dispatcher does) counts as imported: a lazy import is still a dependency.
"""

from __future__ import annotations

import ast
import inspect
import typing
from pathlib import Path

import networkx as nx
import pytest

import mwnav
from mwnav.interfaces import Observation, Tick
from mwnav.navigation.navigator import Navigator

PACKAGE = Path(mwnav.__file__).parent
CORE = {
    "mwnav", "interfaces", "events", "robot", "test_mode", "checks", "arguments", "contracts",
    "lazy",
}  # fmt: skip
# The core's only references upward, all by name and read on first use: the argument checks list
# the owners' names (noise presets, faults, solvers, world limits) without loading them to parse.
LAZY_OWNERS = {
    "mwnav.arguments": {
        "mwnav.sim.noise", "mwnav.sim.faults", "mwnav.mpc.config", "mwnav.ordering.methods",
    },
}  # fmt: skip
ROBOT_SIDE = {"world", "reference", "estimation", "ordering", "mpc", "mapping", "navigation"}
# package -> the packages (beside itself and CORE) it may import at run time
ALLOWED = {
    "world": set(),
    "reference": set(),
    "ordering": set(),
    "mpc": set(),
    "mapping": set(),
    "estimation": {"reference"},
    "sim": {"world", "reference"},
    "navigation": {"world", "reference", "estimation", "ordering", "mpc", "mapping"},
    "mission": ROBOT_SIDE | {"sim"},
    "viz": ROBOT_SIDE | {"sim", "mission"},
    "experiments": ROBOT_SIDE | {"sim", "mission", "viz"},
    "benchmarks": ROBOT_SIDE | {"sim", "mission", "viz", "experiments"},
    "course": ROBOT_SIDE | {"sim", "mission", "viz"},
    "cli": ROBOT_SIDE | {"sim", "mission", "viz", "experiments", "benchmarks", "course"},
}


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _package(module: str) -> str:
    """``mwnav.navigation.targets`` -> ``navigation``; root modules are CORE or named as such."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "mwnav"


def _import_nodes(path: Path) -> list[ast.ImportFrom | ast.Import]:
    """The import statements of ``path`` that run (``if TYPE_CHECKING:`` blocks left out)."""
    found, todo = [], [ast.parse(path.read_text())]
    while todo:
        node = todo.pop()
        if isinstance(node, ast.If) and getattr(node.test, "id", "") == "TYPE_CHECKING":
            todo.extend(node.orelse)
            continue
        if isinstance(node, ast.ImportFrom | ast.Import):
            found.append(node)
        todo.extend(ast.iter_child_nodes(node))
    return found


def _imports(path: Path) -> set[str]:
    """The mwnav modules ``path`` imports at run time."""
    found = set()
    for node in _import_nodes(path):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
        elif isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
    return {name for name in found if name == "mwnav" or name.startswith("mwnav.")}


def _named(path: Path) -> set[str]:
    """The mwnav modules ``path`` names in a string of its own (``"mwnav.sim.noise"``)."""
    strings = {
        node.value
        for node in ast.walk(ast.parse(path.read_text()))
        if isinstance(node, ast.Constant) and isinstance(node.value, str)
    }
    return {s for s in strings if s.startswith("mwnav.") and s in FILES}


FILES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}
MODULES = {name: _imports(path) for name, path in FILES.items()}
PACKAGES = {_module_name(p) for p in PACKAGE.rglob("__init__.py")}
# What each module depends on: its imports and the modules it names to import later.
DEPENDS = {
    name: (MODULES[name] | _named(path)) - LAZY_OWNERS.get(name, set())
    for name, path in FILES.items()
}


def test_every_package_has_a_row_in_the_layering_table():
    subpackages = {_package(n) for n in PACKAGES} - {"mwnav"}
    # ``python -m mwnav`` (mwnav/__main__.py) is the command line's entry, above every layer.
    root_modules = {_package(n) for n in MODULES if n.count(".") == 1} - subpackages - {"__main__"}
    assert subpackages == set(ALLOWED), "add the new package to ALLOWED with what it may import"
    assert root_modules <= CORE, f"root modules outside CORE: {sorted(root_modules - CORE)}"


@pytest.mark.parametrize("name", sorted(n for n in MODULES if _package(n) in ALLOWED))
def test_each_package_imports_only_the_layers_below_it(name):
    own = _package(name)
    bad = {m for m in DEPENDS[name] if _package(m) not in CORE | {own} | ALLOWED[own]} - {"mwnav"}
    assert not bad, f"{name} imports {sorted(bad)}; {own} may import {sorted(ALLOWED[own])}"


def test_the_core_imports_no_package():
    for name in (n for n in MODULES if _package(n) in CORE and n.count(".") <= 1):
        if name == "mwnav":
            continue  # the root only names where the public names live, loaded on first use
        bad = {m for m in DEPENDS[name] if _package(m) not in CORE}
        assert not bad, f"{name} imports {sorted(bad)}"


def test_no_import_cycles_between_modules():
    # Packages' __init__ files only re-export their modules: the dependencies that matter run
    # between modules.
    graph = nx.DiGraph()
    for name, imports in MODULES.items():
        for target in imports - PACKAGES - {name}:
            if target in MODULES and name not in PACKAGES:
                graph.add_edge(name, target)
    assert not list(nx.simple_cycles(graph))


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def _patched_names(call: ast.Call) -> list[str]:
    """What a patch call names, if private: ``monkeypatch.setattr(obj, "_y", ...)``,
    ``monkeypatch.setattr("mwnav.x._y", ...)``, ``mock.patch("mwnav.x._y")``,
    ``mock.patch.object(obj, "_y")``."""
    func = ast.unparse(call.func)
    if not (func.endswith(("setattr", "delattr", "patch", "patch.object", "patch.dict"))):
        return []
    strings = [a.value for a in call.args[:2] if isinstance(a, ast.Constant)]
    found = []
    for text in (t for t in strings if isinstance(t, str)):
        if text.startswith("mwnav.") and any(_private(part) for part in text.split(".")):
            found.append(text)  # a dotted target: "mwnav.x._y"
        elif _private(text) and len(call.args) >= 2 and text == getattr(call.args[1], "value", ""):
            found.append(f"{ast.unparse(call.args[0])}.{text}")  # (object, "_y")
    return found


def _private_uses(path: Path) -> list[str]:
    """``from mwnav.x import _y``, ``mwnav.x._y`` / ``alias._y`` on an imported mwnav module, and
    patches of private names (:func:`_patched_names`)."""
    found, aliases = [], {}
    for node in _import_nodes(path):
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("mwnav"):
            for alias in node.names:
                if alias.name.startswith("_") and not alias.name.startswith("__"):
                    found.append(f"{node.module}.{alias.name}")
                elif f"{node.module}.{alias.name}" in FILES:  # a module imported by name
                    aliases[alias.asname or alias.name] = f"{node.module}.{alias.name}"
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("mwnav") and alias.asname:
                    aliases[alias.asname] = alias.name
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Call):
            found.extend(_patched_names(node))
        if isinstance(node, ast.Attribute) and node.attr.startswith("_"):
            if node.attr.startswith("__"):
                continue
            base = ast.unparse(node.value)
            if base in aliases or base.startswith("mwnav."):
                found.append(f"{aliases.get(base, base)}.{node.attr}")
    return found


@pytest.mark.parametrize("name", sorted(MODULES))
def test_no_private_name_is_imported_from_another_module(name):
    assert not _private_uses(FILES[name]), "make it public where it is owned, or keep it there"


# Members of third-party objects that have no public reader: ipywidgets keeps a widget's CSS
# classes in the synced trait ``_dom_classes`` (``add_class`` writes it, nothing reads it).
THIRD_PARTY_MEMBERS = {"_dom_classes"}


def _private_members(path: Path) -> list[str]:
    """``obj._y`` on any object but the test's own (``self``, ``cls``)."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Attribute) and _private(node.attr):
            base = ast.unparse(node.value)
            if base not in ("self", "cls") and node.attr not in THIRD_PARTY_MEMBERS:
                found.append(f"{base}.{node.attr}")
    return found


def test_the_tests_use_public_names_only():
    tests = Path(__file__).parent
    found = {
        p.name: uses
        for p in sorted(tests.glob("*.py"))
        if (uses := _private_uses(p) + _private_members(p))
    }
    assert not found, "give the code a public seam, or test the behaviour from outside"


def _module_patches(path: Path) -> list[str]:
    """Patches of what a module owns: ``monkeypatch.setattr(x, "name", ...)`` where ``x`` is an
    imported module (mwnav's or a third party's, process-wide either way) or a class or function
    imported from mwnav (``Tables.__init__``), or a dotted ``"mwnav.x.name"``; and
    ``mock.patch("mwnav.x.name")``."""
    modules = {"mwnav"}
    for node in _import_nodes(path):
        if isinstance(node, ast.Import):
            modules.update(alias.asname or alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("mwnav"):
            modules.update(alias.asname or alias.name for alias in node.names)
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if not isinstance(node, ast.Call) or not node.args:
            continue
        func, target = ast.unparse(node.func), node.args[0]
        if not func.endswith(("setattr", "delattr", "patch", "patch.object")):
            continue
        if isinstance(target, ast.Constant) and str(target.value).startswith("mwnav"):
            found.append(str(target.value))
        elif isinstance(target, ast.Name | ast.Attribute):
            base = ast.unparse(target)
            if base.split(".")[0] in modules and len(node.args) >= 2:
                found.append(f"{base}.{getattr(node.args[1], 'value', '?')}")
    return found


# Tests that still replace what a command or a mission calls (the simulator's mission, the
# experiment runner), until those have a seam of their own. The list only shrinks: a file that
# no longer patches must leave it.
PATCHING_TESTS = {"test_cli_contract.py", "test_mission.py", "test_soak.py"}


def test_the_tests_patch_no_module_attribute():
    tests = Path(__file__).parent
    found = {p.name: uses for p in sorted(tests.glob("*.py")) if (uses := _module_patches(p))}
    assert set(found) <= PATCHING_TESTS, {k: v for k, v in found.items() if k not in PATCHING_TESTS}
    assert set(found) == PATCHING_TESTS, f"remove {sorted(PATCHING_TESTS - set(found))}"


@pytest.mark.parametrize(
    "source",
    [
        "import fast_tsp\nmonkeypatch.setattr(fast_tsp, 'find_tour', None)",
        "import mwnav\nmonkeypatch.setattr(mwnav.mission, 'default_max_time', f)",
        "from mwnav.ordering import methods\nmonkeypatch.setattr(methods, 'heuristic', f)",
        "monkeypatch.setattr('mwnav.mission.simulation.simulate', f)",
        "mock.patch('mwnav.mission.simulate')",
        "from mwnav.ordering.tables import Tables\nmonkeypatch.setattr(Tables, '__init__', f)",
    ],
)
def test_module_patches_are_found(source, tmp_path):
    path = tmp_path / "test_x.py"
    path.write_text(source)
    assert _module_patches(path)


def test_patching_a_tests_own_object_is_no_module_patch(tmp_path):
    path = tmp_path / "test_x.py"
    path.write_text("monkeypatch.setattr(planner, 'rng', 3)\nmonkeypatch.setenv('X', '1')\n")
    assert not _module_patches(path)


@pytest.mark.parametrize(
    "source",
    [
        "from mwnav.ordering.held_karp import _Refine",
        "import mwnav.ordering.held_karp as hk\nhk._Refine",
        "monkeypatch.setattr(hk, '_Refine', None)",
        "monkeypatch.setattr(Tables, '_dense', broken)",
        "monkeypatch.setattr('mwnav.mission.simulation._check', None)",
        "monkeypatch.delattr('mwnav.ordering.blocked._INDICES')",
        "mock.patch('mwnav.ordering.held_karp._OverBudget')",
        "mock.patch.object(Tables, '_dense')",
        "with patch('mwnav.sim._truth'): pass",
    ],
)
def test_private_uses_catches_imports_attributes_and_patches(source, tmp_path):
    path = tmp_path / "test_x.py"
    path.write_text(source)
    assert _private_uses(path)


def test_private_uses_lets_public_patches_and_dunders_pass(tmp_path):
    path = tmp_path / "test_x.py"
    path.write_text(
        "monkeypatch.setattr(mwnav, 'simulate', f)\nmonkeypatch.setenv('_X', '1')\n"
        "monkeypatch.setattr(obj, '__call__', f)\nmock.patch('mwnav.mission.simulate')\n"
        "x = mwnav.__version__\n"
    )
    assert not _private_uses(path)


def test_the_navigator_step_is_typed_end_to_end():
    hints = typing.get_type_hints(Navigator.step)
    assert hints["observation"] is Observation and hints["return"] is Tick
    assert inspect.signature(Navigator.step).parameters["dt"].annotation in ("float", float)
