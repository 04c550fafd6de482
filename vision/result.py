"""What the pipeline reports of one recording (`vision.pipeline.Processor`, `vision.symbols_from_recording`): its
symbols, the events they came from, and how long each stage took (the JSON of ``mgc vision --format json``,
docs/cli.md)."""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Event:
    frame: int        # confirmed then (or, confirmed at the recording's end, first seen then: `Processor.finish`)
    symbol: str       # in the recording's track numbering (before renumbering)
    made: bool = True


@dataclass(frozen=True)
class Result:
    """Symbols of one recording, with how long each stage took."""

    path: str
    symbols: tuple[str, ...]
    frames: int
    seconds: float
    stages: dict = field(default_factory=dict, compare=False)
    events: tuple[Event, ...] = ()
    plane_fits: int = 0

    @property
    def fps(self) -> float:
        return self.frames / self.seconds if self.seconds > 0 else 0.0

    def to_json(self) -> dict:
        return {"path": self.path, "symbols": list(self.symbols), "frames": self.frames,
                "fps": round(self.fps, 2), "seconds": round(self.seconds, 4),
                "stages": {k: round(v, 4) for k, v in self.stages.items()}, "plane_fits": self.plane_fits,
                "events": [{"frame": e.frame, "symbol": e.symbol, "made": e.made} for e in self.events]}
