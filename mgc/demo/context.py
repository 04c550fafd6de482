"""The values the demo's stages share: options, the per-run context (output folder, the results of earlier
stages), a stage and its outcome, and the whole run's result (`summary()` is what ``mgc demo --format json``
prints)."""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import grammars

from mgc.output import atomic_write
from mgc.progress import Progress

DEFAULT_OUT = "mgc-demo"

DEFAULT_FRAMES = 2
"""Video frames per phase of each demonstrated move (start, approach, carry, retract, idle) of the synthetic
recordings. The generator's own defaults (3, 2, 3, 2, 3) give 73–83 frames per demonstration; 2 gives about
half as many, which the vision pipeline reads just as well, and keeps the demo well under two minutes on
two cores (docs/cli.md, `mgc demo`)."""

FORMAT = "mgc-demo/1"


class StageFailed(Exception):
    """A stage could not do its job: `message` says why, `details` (shown with --verbose) say more."""

    def __init__(self, message: str, details: list[str] | None = None, data: dict | None = None):
        super().__init__(message)
        self.message = message
        self.details = list(details or [])
        self.data = dict(data or {})


@dataclass(frozen=True)
class DemoOptions:
    """What `run_demo` runs on: the report folder, the grammars folder, recordings and their frames."""

    out: Path = Path(DEFAULT_OUT)
    grammars_dir: Path | None = None
    frames: int = DEFAULT_FRAMES
    recordings: tuple[Path, ...] = ()
    jobs: int | None = None
    verbose: bool = False

    def grammar(self, *parts: str) -> Path:
        """A file of the grammars folder (`--grammars DIR`, else the shipped one)."""
        return (self.grammars_dir / Path(*parts)) if self.grammars_dir is not None else grammars.path(*parts)

    def grammar_files(self) -> list[Path]:
        if self.grammars_dir is None:
            return grammars.shipped_grammars()
        return sorted(p for p in self.grammars_dir.iterdir() if p.suffix == ".mg")


@dataclass(frozen=True)
class StageOutcome:
    """One stage's result: status ``ok``, ``failed`` or ``skipped``, its key numbers and files."""

    name: str
    part: str
    title: str
    status: str
    seconds: float
    data: dict = field(default_factory=dict)
    message: str | None = None
    details: tuple[str, ...] = ()

    def to_json(self) -> dict:
        out = {k: v for k, v in self.data.items() if not k.startswith("_")}
        out.update(name=self.name, part=self.part, title=self.title, status=self.status,
                   seconds=round(self.seconds, 3), message=self.message)
        return out


@dataclass(frozen=True)
class Stage:
    """A stage of the demo: its name, which part it belongs to, what it needs, and the function that runs it."""

    name: str
    part: str
    title: str
    needs: tuple[str, ...]
    run: Callable[["DemoContext"], dict]


@dataclass
class DemoContext:
    """What stages share while the demo runs: the options, the progress bars, earlier stages' results."""

    options: DemoOptions
    progress: Progress
    results: dict[str, dict] = field(default_factory=dict)

    @property
    def out(self) -> Path:
        return self.options.out

    def write_json(self, relative: str, value: Any) -> str:
        path = self.out / relative
        atomic_write(path, json.dumps(value, ensure_ascii=False, indent=2) + "\n")
        return str(path)


@dataclass(frozen=True)
class DemoResult:
    """Every stage's outcome, the total time and the files written."""

    options: DemoOptions
    stages: tuple[StageOutcome, ...]
    seconds: float
    files: dict

    @property
    def ok(self) -> bool:
        return all(s.status == "ok" for s in self.stages)

    @property
    def exit_code(self) -> int:
        return 0 if self.ok else 1

    def stage(self, name: str) -> StageOutcome:
        return next(s for s in self.stages if s.name == name)

    def summary(self) -> dict:
        return {"format": FORMAT, "ok": self.ok, "out": str(self.options.out), "frames": self.options.frames,
                "seconds": round(self.seconds, 2), "stages": [s.to_json() for s in self.stages],
                "files": dict(self.files)}
