"""Packages whose names load on first use: one ``__getattr__`` and ``__dir__`` for all of them.

``import mwnav`` and ``mwnav --help`` must not wait for CasADi, pymunk, networkx and scipy, so
the root package and the subpackages name where each public name lives and import it only when
it is first asked for (PEP 562, a module's ``__getattr__``). A package ends with::

    __getattr__, __dir__ = lazy_exports(__name__, _WHERE, __all__)

where ``_WHERE`` maps each name to the submodule (relative to the package) that defines it. An
attribute that is no name of ``_WHERE`` is tried as a submodule (``mwnav.sim``), so
``import mwnav; mwnav.sim.Simulator`` works without importing :mod:`mwnav.sim` first.

Examples
--------
>>> import mwnav.estimation as estimation
>>> "PoseEstimator" in dir(estimation)
True
>>> estimation.no_such_name
Traceback (most recent call last):
...
AttributeError: module 'mwnav.estimation' has no attribute 'no_such_name'
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping, Sequence

__all__ = ["lazy_exports"]


def lazy_exports(
    package: str, where: Mapping[str, str], public: Sequence[str]
) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """The ``__getattr__`` and ``__dir__`` of ``package``, which re-exports ``where``'s names.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    where : mapping
        Public name -> the submodule of ``package`` that defines it (``"config"``,
        ``"navigation.adaptive"``).
    public : sequence of str
        The package's ``__all__``, listed by ``dir()`` before they are loaded.
    """

    def __getattr__(name: str) -> object:
        """Import a re-exported name, or a submodule, on first use."""
        if name in where:
            value = getattr(importlib.import_module(f"{package}.{where[name]}"), name)
        else:
            try:
                value = importlib.import_module(f"{package}.{name}")
            except ModuleNotFoundError as err:
                if err.name != f"{package}.{name}":
                    raise  # a missing dependency of a real submodule: say so
                raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        vars(sys.modules[package])[name] = value  # cached: the next lookup does not come here
        return value

    def __dir__() -> list[str]:
        return sorted({*vars(sys.modules[package]), *public})

    return __getattr__, __dir__
