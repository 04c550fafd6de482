"""Headless Chromium for the browser tests (the 3D replay, the teleoperation console): the system's Chromium
(Debian's ``chromium``; `.ci/run` installs it when absent) driven by Playwright. Without either the test is
skipped, saying which is missing — no test depends on a browser being present or absent."""
from __future__ import annotations

import shutil

import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
"""The system's Chromium, or None."""

CHROMIUM_FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"]
"""Flags for a headless run as root in a container, with no network traffic of the browser's own."""


def playwright_sync():
    """Playwright's sync API (`playwright.sync_api`), or skip the calling test saying what is missing."""
    if CHROMIUM is None:
        pytest.skip("headless Chromium is not installed (.ci/run installs Debian's chromium when absent)")
    return pytest.importorskip("playwright.sync_api", reason="Playwright's Python package is not installed")
