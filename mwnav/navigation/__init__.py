"""The navigator: one control tick from sensor readings to a command, and what it decides with.

:mod:`~mwnav.navigation.navigator` is the loop; its settings are in
:mod:`~mwnav.navigation.config`; the choice of targets in :mod:`~mwnav.navigation.targets`;
the adaptive behaviours (Section IV-E) in :mod:`~mwnav.navigation.adaptive`; contact,
localisation integrity and recovery in :mod:`~mwnav.navigation.contact`,
:mod:`~mwnav.navigation.localization`, :mod:`~mwnav.navigation.safety` and
:mod:`~mwnav.navigation.recovery`; the authors' own rules in :mod:`~mwnav.navigation.authors`.
"""

from mwnav.navigation.config import NavigatorConfig
from mwnav.navigation.navigator import Navigator

__all__ = ["Navigator", "NavigatorConfig"]
