"""The web console (placeholder until the viser console lands)."""
from __future__ import annotations


def serve_console(session, path, **options) -> int:
    raise NotImplementedError
