"""The `mgc` command line: a thin dispatcher over the subcommand modules in `mgc.commands`.

Each module in `mgc/commands/` defines ``register(subparsers)`` that adds its parser and sets
``func(args) -> int``. Adding a command is adding a module; this file does not change.
"""
from __future__ import annotations

import argparse
from dataclasses import replace
import importlib
import os
import pkgutil
import sys
import traceback
from importlib.metadata import PackageNotFoundError, version

from dsl.core import Diagnostic, MgError, Span, did_you_mean, error, os_error_text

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
    sub = parser.add_subparsers(dest="mgc_command", metavar="COMMAND")  # "command" is an argument of plan
    available = _command_modules()
    first = next((a for a in (argv or []) if not a.startswith("-")), None)
    chosen = [available[first]] if first in available else sorted(available.values())
    for name in chosen:
        importlib.import_module(f"{commands.__name__}.{name}").register(sub)
    parser.mgc_commands = sub.choices  # argparse keeps them private: for a command's own usage on a bad argument
    return parser


def _unknown_command(parser: argparse.ArgumentParser, argv: list[str], available: dict[str, str]) -> None:
    """A first word that names no command: the top-level usage with the nearest commands (exit 2)."""
    first = next((a for a in argv if not a.startswith("-")), None)
    if first is None or first in available or argv.index(first) != 0 and argv[0].startswith("-"):
        return
    hint = did_you_mean(first, available)
    parser.error(f"unknown command {first!r}" + (f"; {hint}" if hint else f" (commands: {', '.join(sorted(available))})"))


def _intermixed(parser: argparse.ArgumentParser, args: argparse.Namespace, argv: list[str],
                extras: list[str]) -> tuple[argparse.Namespace, list[str]]:
    """The command's arguments read again with options allowed between its positionals, as users write them
    (``mgc recognize FILE.mg --format json GO_TO(block1)``, ``mgc check a.mg --format json b.mg``): argparse
    takes a command's positionals in one go, so words after an option were left over. Only when the
    command takes no "the rest of the line" argument; what is still left over is then really unknown."""
    target = getattr(parser, "mgc_commands", {}).get(getattr(args, "mgc_command", None))
    if target is None or any(a.nargs in (argparse.REMAINDER, argparse.PARSER) for a in target._actions):
        return args, extras
    start = argv.index(args.mgc_command) + 1
    again, extras = target.parse_known_intermixed_args(argv[start:])
    for name, value in vars(again).items():
        setattr(args, name, value)
    return args, extras


def _unrecognized(parser: argparse.ArgumentParser, args: argparse.Namespace, extras: list[str]) -> None:
    """Arguments the command does not take: *its* usage (not the top level's), with the nearest options."""
    target = getattr(parser, "mgc_commands", {}).get(getattr(args, "mgc_command", None)) or parser
    known = [o for a in target._actions for o in a.option_strings]
    hints = []
    for extra in extras:
        word = extra.split("=", 1)[0]
        if word.startswith("-"):
            hint = did_you_mean(word, known)
            if hint:
                hints.append(f"{word}: {hint}")
    if len(extras) == 1 and hints:
        target.error(f"unrecognized argument: {extras[0]}; {hints[0].split(': ', 1)[1]}")
    target.error(f"unrecognized argument{'s' * (len(extras) != 1)}: {' '.join(extras)}"
                 + (f" ({'; '.join(hints)})" if hints else ""))


INTERNAL = "E012"
"""The code of an internal error: something the program did not expect (a bug, or the machine out of memory)."""

OS_ERROR = "E013"
"""The code of an operating-system error on a file that no command turned into its own diagnostic."""


def _internal(exc: BaseException) -> Diagnostic:
    """A diagnostic for an exception no command handled: what happened, in one line, without a traceback."""
    if isinstance(exc, OSError):
        where = exc.filename if isinstance(exc.filename, str) else "<unknown>"
        return error(OS_ERROR, os_error_text(exc), Span.unknown(where))
    if isinstance(exc, MemoryError):
        return error(INTERNAL, "out of memory: the input is too large for this machine", Span.unknown("<mgc>"))
    if isinstance(exc, RecursionError):
        text = "internal error: recursion too deep (nesting the program does not bound; please report it)"
    elif isinstance(exc, UnicodeError):
        text = f"internal error: text that is not valid in its encoding ({type(exc).__name__}; please report it)"
    else:
        text = f"internal error: {type(exc).__name__} (a bug; please report it with the command and its input)"
    return error(INTERNAL, text, Span.unknown("<mgc>"),
                 "set MGC_TRACEBACK=1 to see where it happened")


def main(argv: list[str] | None = None) -> int:
    """Run one `mgc` command: its exit code. Bad input is a located diagnostic and exit 1, a usage error exit 2;
    no exception leaves as a traceback (an unexpected one is E012, an operating-system one E013)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv)
    _unknown_command(parser, argv, _command_modules())
    args, extras = parser.parse_known_args(argv)
    if extras:
        args, extras = _intermixed(parser, args, argv, extras)
    if extras:
        _unrecognized(parser, args, extras)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except MgError as exc:
        _report(_located(exc), _format(args))
        return 1
    except KeyboardInterrupt:
        print("mgc: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        _quiet_stdout()
        return 0
    except Exception as exc:  # noqa: BLE001 - the last line of defence: no traceback reaches the user
        if os.environ.get("MGC_TRACEBACK"):
            traceback.print_exc()
        _report([_internal(exc)], _format(args))
        return 1


def _format(args: argparse.Namespace) -> str:
    """The output format of the command, read after it ran (a command may settle it itself: `mgc vision`)."""
    return "json" if getattr(args, "format", None) == "json" else "text"


def _located(exc: MgError) -> list[Diagnostic]:
    """The diagnostics of `exc`; one that no input file explains (``<unknown>``: a limit, an option out of its
    range checked by the library, such as ``--start-frames -5`` or a beam of 0) is located at the command line,
    the only other input a command has."""
    return [replace(d, span=Span.unknown("<command line>")) if d.span.file == "<unknown>" else d
            for d in exc.diagnostics]


def _report(diagnostics, fmt: str) -> None:
    try:
        print_diagnostics(diagnostics, fmt=fmt)
    except BrokenPipeError:
        _quiet_stdout()


def _quiet_stdout() -> None:
    """After a closed pipe (``mgc … | head``), point stdout at /dev/null so that the interpreter's final flush
    does not complain."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


if __name__ == "__main__":
    sys.exit(main())
