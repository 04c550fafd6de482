"""The construction kit of seed 001 (Fig. 8's wooden bars and screws): object types, bar and screw kinds,
and `load_kit`, which reads a kit geometry file (the shipped one is ``grammars/kit.json``)."""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from dsl.core import MgError, Span, error


BAR = 0
SCREW = 1
TYPE_NAMES = {BAR: "bar", SCREW: "screw"}
SCREW_KIND = "screw"

E_SYMBOL = "E801"
"""A connection symbol that is not of the form ``p.q-r→x.y-z``."""
E_CONNECTION = "E802"
"""A connection the kit cannot make (wrong object types, hole out of range, hole already taken)."""
E_KIT = "E803"
"""A kit geometry file that is missing, not JSON, or lacks a field."""
E_LAYOUT = "E804"
"""A connection graph whose closed loops cannot be laid out flat."""


# ----------------------------------------------------------------------------------------------- kit


@dataclass(frozen=True)
class BarKind:
    """A bar: a flat wooden slat with holes at fixed offsets; `holes[r]` is hole r's offset (metres from the
    centre along the bar's long axis)."""

    name: str
    length: float
    width: float
    thickness: float
    holes: tuple[float, ...]
    hole_diameter: float
    colour: tuple[int, int, int]

    def mirror(self, hole: int) -> int:
        """The hole that `hole` becomes when the bar is turned end for end (the one at the opposite offset)."""
        target = -self.holes[hole]
        return min(range(len(self.holes)), key=lambda i: abs(self.holes[i] - target))

    def along(self) -> tuple[int, ...]:
        """Hole numbers in order along the bar, from negative to positive offset."""
        return tuple(sorted(range(len(self.holes)), key=lambda i: self.holes[i]))


@dataclass(frozen=True)
class ScrewKind:
    """A screw seen from above: a round head with a brightly coloured dot (Section III.C)."""

    head_diameter: float
    head_height: float
    shaft_length: float
    colour: tuple[int, int, int]
    dot_diameter: float
    dot_colour: tuple[int, int, int]


@dataclass(frozen=True)
class Kit:
    """The construction set's geometry, loaded from `grammars/kit.json` by `load_kit`."""

    bars: tuple[BarKind, ...]
    screw: ScrewKind
    default_bar: str
    clearance: float
    source: str = field(default="<memory>", compare=False)

    def bar(self, name: str) -> BarKind:
        for b in self.bars:
            if b.name == name:
                return b
        raise MgError(f"unknown bar kind {name!r} (the kit has {', '.join(b.name for b in self.bars)})",
                      Span.unknown(self.source), code=E_KIT)

    def points(self, obj, kind: str | None = None) -> int:
        """How many connection points an object (an `ObjectId`) of this kind has."""
        if obj.type == SCREW:
            return 1
        return len(self.bar(kind or self.default_bar).holes)


def load_kit(path: str | Path) -> Kit:
    """Read the kit geometry from `path` (the shipped one is ``grammars/kit.json``; the application passes its
    path in); a missing field or a malformed file is an `MgError` naming the file."""
    where = Path(path)
    span = Span.unknown(str(where))
    try:
        data = json.loads(where.read_text(encoding="utf-8"))
    except OSError as exc:
        raise MgError(f"cannot read kit file: {exc.strerror or exc}", span, code=E_KIT) from None
    except json.JSONDecodeError as exc:
        raise MgError([error(E_KIT, f"kit file is not JSON: {exc.msg}",
                             Span(str(where), exc.lineno, exc.colno, exc.lineno, exc.colno + 1))]) from None
    try:
        bars = tuple(
            BarKind(name, float(b["length"]), float(b["width"]), float(b["thickness"]),
                    tuple(float(h) for h in b["holes"]), float(b["hole_diameter"]),
                    tuple(int(c) for c in b["colour"]))  # type: ignore[arg-type]
            for name, b in sorted(data["bars"].items()))
        s = data["screw"]
        screw = ScrewKind(float(s["head_diameter"]), float(s["head_height"]), float(s["shaft_length"]),
                          tuple(int(c) for c in s["colour"]), float(s["dot_diameter"]),  # type: ignore[arg-type]
                          tuple(int(c) for c in s["dot_colour"]))  # type: ignore[arg-type]
        kit = Kit(bars, screw, str(data["default_bar"]), float(data["clearance"]), str(where))
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise MgError(f"kit file lacks or mistypes a field: {exc}", span, code=E_KIT) from None
    kit.bar(kit.default_bar)
    return kit
