"""The `mgc` command line: a thin dispatcher over the subcommand modules in `mgc.commands`.

Each module in `mgc/commands/` defines ``register(subparsers)`` that adds its parser and sets
``func(args) -> int``. Adding a command is adding a module; this file does not change.
"""
from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from importlib.metadata import PackageNotFoundError, version

from dsl.core import MgError

from mgc import commands
from mgc.output import print_diagnostics


def _version() -> str:
    try:
        return version("motion-grammar")
    except PackageNotFoundError:  # running from a source tree without installation
        return "0+unknown"


def _command_modules() -> dict[str, str]:
    """Command name → module name, found without importing anything (``import_hddl`` → ``import-hddl``)."""
    return {info.name.replace("_", "-"): info.name
            for info in pkgutil.iter_modules(commands.__path__) if not info.name.startswith("_")}


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The argument parser; when `argv` names a command, only that command's module is imported.

    Importing every command pulls in scipy, FCL and matplotlib; ``mgc check`` should not pay for them.
    """
    parser = argparse.ArgumentParser(
        prog="mgc",
        description="motion-grammar: robot tasks as languages, from one .mg file.",
    )
    parser.add_argument("--version", action="version", version=f"mgc {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    available = _command_modules()
    first = next((a for a in (argv or []) if not a.startswith("-")), None)
    chosen = [available[first]] if first in available else sorted(available.values())
    for name in chosen:
        importlib.import_module(f"{commands.__name__}.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except MgError as exc:
        print_diagnostics(exc.diagnostics, fmt=getattr(args, "format", "text"))
        return 1
    except KeyboardInterrupt:
        print("mgc: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":
    sys.exit(main())
