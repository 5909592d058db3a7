"""The test-mode switch: ``MWNAV_TEST_MODE=1`` (set by ``make test``) shortens long loops.

Notebooks, tutorials and benchmarks call :func:`under_test` to run a few seconds instead of
minutes under test, as Tedrake's course notebooks do with ``running_as_notebook``.

Examples
--------
>>> import os
>>> saved = os.environ.get("MWNAV_TEST_MODE")
>>> os.environ["MWNAV_TEST_MODE"] = "0"
>>> under_test()
False
>>> os.environ["MWNAV_TEST_MODE"] = "1"
>>> under_test()
True
>>> if saved is None:
...     del os.environ["MWNAV_TEST_MODE"]
... else:
...     os.environ["MWNAV_TEST_MODE"] = saved
"""

from __future__ import annotations

import os

__all__ = ["under_test"]


def under_test() -> bool:
    """True when ``MWNAV_TEST_MODE`` is set to anything but ``""`` or ``"0"``."""
    return os.environ.get("MWNAV_TEST_MODE", "") not in ("", "0")
