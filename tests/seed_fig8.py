"""Fig. 8 of seed 001: the three demonstration strings, read from the shipped `grammars/demos/fig8.txt`."""
from __future__ import annotations

import grammars
from dsl.learn import read_sample

FIG8: list[list[str]] = [list(s) for s in read_sample(str(grammars.path("demos", "fig8.txt"))).positive]
"""The demonstrations, one list of connection symbols each, in the order of the figure."""

FAST_SCRIPT = dict(start_frames=2, approach_frames=1, carry_frames=1, retract_frames=1, idle_frames=2)
"""Few frames per move for synthetic recordings in tests (every stage still runs)."""
