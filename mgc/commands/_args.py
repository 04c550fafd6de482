"""Argument types shared by the subcommands (argparse `type=` callables with clear messages)."""
from __future__ import annotations

import argparse


def positive_int(text: str) -> int:
    """A positive integer option value: ``--max-nodes 5000``."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def positive_float(text: str) -> float:
    """A positive number option value: ``--timeout 30``, ``--timeout 0.5``."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text}")
    return value
