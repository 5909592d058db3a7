"""Root conftest: doctests get ``np`` and ``mwnav`` in their namespace; plots stay headless."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture(autouse=True)
def _doctest_namespace(doctest_namespace):
    import mwnav

    doctest_namespace["np"] = np
    doctest_namespace["mwnav"] = mwnav
