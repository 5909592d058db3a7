"""Shared test set-up: headless plotting, quiet progress bars."""

import os

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("MWNAV_TEST_MODE", "1")
