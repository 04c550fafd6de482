"""``mgc verify FILE.mg [--format text|json|sarif|html] [-o OUT]``: evaluate every ``check`` claim and the
built-in properties; exit 1 when any property fails (a claim or a built-in) or a claim cannot be decided
(``--strict``: also anything undecided or not evaluated, which is otherwise a warning). The JSON shape is
documented in docs/cli.md."""
from __future__ import annotations

import sys

import dsl
import verify

from mgc import shipped
from mgc.output import atomic_write
from mgc.commands._args import output_path, positive_int


def register(subparsers) -> None:
    p = subparsers.add_parser("verify", help="verify the claims and built-in properties of a .mg file",
                              description="Prove or refute every `check` claim of FILE.mg (automata, grammars, "
                                          "HTN domain) with counterexamples; exit 1 when a claim fails.")
    p.add_argument("file", metavar="FILE.mg")
    p.add_argument("--format", choices=verify.FORMATS, default="text")
    p.add_argument("-o", "--output", type=output_path, metavar="OUT", help="write the report to OUT (atomically) instead of stdout")
    defaults = verify.VerifyOptions()
    p.add_argument("--ambiguity-bound", type=positive_int, default=defaults.ambiguity_bound, metavar="N",
                   help=f"longest string for `unambiguous` without a bound (default {defaults.ambiguity_bound})")
    p.add_argument("--ambiguity-limit", type=positive_int, default=defaults.ambiguity_limit, metavar="N",
                   help="entries the bounded ambiguity search may hold")
    p.add_argument("--product-limit", type=positive_int, default=defaults.product_limit, metavar="N",
                   help="items of the grammar × automaton product for `within`")
    p.add_argument("--plan-length", type=positive_int, default=defaults.plan_length, metavar="N",
                   help=f"longest plan (actions) for dynamic-logic and HTN checks (default {defaults.plan_length})")
    p.add_argument("--max-plans", type=positive_int, default=defaults.max_plans, metavar="N",
                   help=f"most plans enumerated per claim (default {defaults.max_plans})")
    p.add_argument("--max-states", type=positive_int, default=defaults.max_states, metavar="N",
                   help=f"most DFA states a subset construction may create (default {defaults.max_states})")
    p.add_argument("--no-builtins", action="store_true", help="evaluate only the `check` claims")
    p.add_argument("--strict", action="store_true",
                   help="also fail on built-in properties left undecided and on anything not evaluated")
    p.set_defaults(func=run)


def run(args) -> int:
    domain = dsl.load(args.file)
    options = shipped.verify_options(
        ambiguity_bound=args.ambiguity_bound, ambiguity_limit=args.ambiguity_limit,
        product_limit=args.product_limit, plan_length=args.plan_length, max_plans=args.max_plans,
        max_states=args.max_states,
        builtins=not args.no_builtins, strict=args.strict)
    report = verify.run(domain, options)
    text = verify.render(report, args.format)
    if args.output:
        atomic_write(args.output, text)
        if args.format != "json":
            print(f"{args.output}: {report.headline()}")
    else:
        sys.stdout.write(text)
    return report.exit_code
