"""The navigator: one control tick from sensor readings to a command, and what it decides with.

:mod:`~mwnav.navigation.navigator` is the loop; its settings are in
:mod:`~mwnav.navigation.config`; the choice of targets in :mod:`~mwnav.navigation.targets`;
the adaptive behaviours (Section IV-E) in :mod:`~mwnav.navigation.adaptive`; contact,
localisation integrity and recovery in :mod:`~mwnav.navigation.contact`,
:mod:`~mwnav.navigation.localization`, :mod:`~mwnav.navigation.safety` and
:mod:`~mwnav.navigation.recovery`; the authors' own rules in :mod:`~mwnav.navigation.authors`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from mwnav.lazy import lazy_exports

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

__getattr__, __dir__ = lazy_exports(__name__, _WHERE, __all__)
