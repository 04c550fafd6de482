"""Pausing Python's cyclic garbage collector around work that allocates many objects and no cycles.

The front end (tokens, trees, AST and IR nodes) and the HTN search (states, nodes, cons cells) allocate
hundreds of thousands of small objects that cannot be cyclic garbage; the collector would walk them again and
again — a third of the front end's time on a 10,000-line file, an eighth of a 40-block plan's. Reference
counting still frees everything as it goes; collection resumes after (and stays off if it was off).
"""
from __future__ import annotations

import gc
from contextlib import contextmanager
from typing import Iterator


@contextmanager
def cyclic_gc_paused() -> Iterator[None]:
    """The block runs with the cyclic collector disabled (nested uses are fine)."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()
