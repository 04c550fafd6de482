"""The shipped `.mg` files, robot description and demonstrations, found after any kind of install."""
from __future__ import annotations

from importlib.resources import files
from pathlib import Path


def path(*parts: str) -> Path:
    """Filesystem path of a shipped file: ``grammars.path("pick_up.mg")``."""
    return Path(str(files(__name__).joinpath(*parts)))


def shipped_grammars() -> list[Path]:
    """Every shipped `.mg` file at the top of the package, sorted by name."""
    return sorted(p for p in path().iterdir() if p.suffix == ".mg")
