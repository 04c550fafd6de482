"""Argument types shared by the subcommands (argparse `type=` callables with clear messages)."""
from __future__ import annotations

import argparse
import os

from dsl.core import MgError, Span, error


def positive_int(text: str) -> int:
    """A positive integer option value: ``--max-nodes 5000``."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def non_negative_int(text: str) -> int:
    """A count that may be zero: ``--report-limit 0``, ``-k 0``."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {value}")
    return value


def port(text: str) -> int:
    """A TCP port, 0 for any free one: ``--port 8080``."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a port number, got {text!r}") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"expected a port number from 0 to 65535, got {value}")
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
