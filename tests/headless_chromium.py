"""Debian's Chromium for the browser tests: where it is, and the flags every launch shares."""

from __future__ import annotations

import os
import shutil

import pytest

# WebGL without a GPU (SwiftShader), and nothing the browser would fetch on its own.
LAUNCH_ARGS = [
    "--no-sandbox",
    "--use-gl=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
NO_NAMES = "--host-resolver-rules=MAP * ~NOTFOUND"  # belt and braces: no host name resolves


def executable() -> str:
    """The Chromium binary; the test is skipped where there is none."""
    for candidate in (
        "/usr/bin/chromium",
        shutil.which("chromium"),
        shutil.which("chromium-browser"),
    ):
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    pytest.skip("headless Chromium not found: .ci/run installs it (apt-get install chromium)")
