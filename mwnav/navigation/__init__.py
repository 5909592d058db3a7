"""The navigator: one control tick from sensor readings to a command, and what it decides with.

:mod:`~mwnav.navigation.navigator` is the loop; its settings are in
:mod:`~mwnav.navigation.config`; the choice of targets in :mod:`~mwnav.navigation.targets`;
the adaptive behaviours (Section IV-E) in :mod:`~mwnav.navigation.adaptive`; contact,
localisation integrity and recovery in :mod:`~mwnav.navigation.contact`,
:mod:`~mwnav.navigation.localization`, :mod:`~mwnav.navigation.safety` and
:mod:`~mwnav.navigation.recovery`; the authors' own rules in :mod:`~mwnav.navigation.authors`.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

# Where each name lives: imported on first use (module ``__getattr__``), so that a light
# module of the package (read by ``mwnav --help`` or a usage check) does not load the rest.
_WHERE = {
    "NavigatorConfig": "config",
    "Navigator": "navigator",
}

if TYPE_CHECKING:  # for type checkers and editors: the same names, imported eagerly
    from mwnav.navigation.config import NavigatorConfig
    from mwnav.navigation.navigator import Navigator

__all__ = ["Navigator", "NavigatorConfig"]


def __getattr__(name: str) -> object:
    """Import a re-exported name, or a submodule, on first use."""
    if name in _WHERE:
        value = getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
    else:
        try:
            value = importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as err:
            if err.name != f"{__name__}.{name}":
                raise  # a missing dependency of a real submodule: say so
            raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    globals()[name] = value  # cached: the next lookup does not come here
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
