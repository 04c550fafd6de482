"""``mgc demo``: run the product on the shipped defaults (`mgc.demo`) and report."""
from __future__ import annotations

from ..demo import DEFAULT_OUT, check_and_compile_shipped


def register(subparsers) -> None:
    p = subparsers.add_parser("demo", help="run the seed scenarios on the shipped grammars",
                              description="Check and compile every shipped grammar, writing the compiled "
                                          "JSON into the output folder.")
    p.add_argument("--out", default=DEFAULT_OUT, metavar="DIR", help=f"output folder (default {DEFAULT_OUT})")
    p.set_defaults(func=run)


def run(args) -> int:
    return check_and_compile_shipped(args.out)
