"""Argument types shared by the subcommands (argparse `type=` callables with clear messages)."""
from __future__ import annotations

import argparse
import os

from dsl.core import MgError, Span, error


def _integer(low: int, high: int | None, what: str):
    """An argparse type for an integer from `low` to `high` (no upper bound when None), named `what`."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
        if value < low or (high is not None and value > high):
            raise argparse.ArgumentTypeError(f"expected {what}, got {value}")
        return value
    return parse


positive_int = _integer(1, None, "a positive integer")
"""A positive integer option value: ``--max-nodes 5000``.

>>> positive_int("5000")
5000
"""
non_negative_int = _integer(0, None, "a non-negative integer")
"""A count that may be zero: ``--report-limit 0``, ``-k 0``."""
port = _integer(0, 65535, "a port number from 0 to 65535")
"""A TCP port, 0 for any free one: ``--port 8080``."""


def positive_float(text: str) -> float:
    """A positive number option value: ``--timeout 30``, ``--timeout 0.5``."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text}")
    return value


def output_path(text: str) -> str:
    """An output file or folder option value (``-o plan.json``, ``--out DIR``): anything but the empty string,
    which would otherwise read as "no output" and send the result to stdout unasked.

    >>> output_path("plan.json")
    'plan.json'
    >>> output_path("")
    Traceback (most recent call last):
    argparse.ArgumentTypeError: expected a path, got an empty one
    """
    if not text:
        raise argparse.ArgumentTypeError("expected a path, got an empty one")
    return text


def source_first(args: argparse.Namespace, file: str = "file", text: str = "text", usage: str = "") -> None:
    """MgError (E014, at ``<command line>``) when the `.mg` file and the text after it look swapped: the file
    argument names nothing on disk while the text names a file (``mgc parse "pick up the block" FILE.mg``)."""
    path, words = getattr(args, file, None), getattr(args, text, None)
    if not path or not words or os.path.exists(path) or not os.path.isfile(words):
        return
    hint = f"; write {usage}" if usage else ""
    raise MgError(error("E014", f"the arguments look swapped: {words!r} is a file and {path!r} is not{hint}",
                        Span.unknown("<command line>")))
