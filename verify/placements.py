"""Collision-free placements and arm paths of an assembly, checked statically (seed 001, Section VI).

For an automaton whose symbols are connection symbols (``p.q-r→x.y-z``), each word is an assembly plan: the
pick-and-place grammar of Fig. 13 places its parts, in order, at the poses planned from the whole connection
graph, and moves the arm along Fig. 12's profiles. `kinematics.assembly.static_check` runs exactly the
checks `mgc simulate` makes before each move — every placement against the parts already there, every arm
path (predicted with Eq. (2)) with the carried part — and a failure names the objects in contact.

Before that, each word gets the reach checks `mgc simulate` makes before anything moves
(`kinematics.assembly.site_layout` and `up_front_reach`): the layout fits the arm's assembly site,
every screw reaches into each bar it joins, and every planned and loose grasp has an IK solution within the
joint limits; a failure names the part and the joint(s), as simulate's E805 does.

* claim ``check A collision_free [N]``: the first N words of A (default every word, at most
  `MAX_ASSEMBLY_WORDS`), each reachable and collision-free;
* built-in: the first word of the file's first assembly automaton (the string `mgc simulate` runs):
  ``assembly.reachable``, then ``assembly.collision_free``.

Both need the arm and the kit, passed in as ``VerifyOptions(robot=…, kit=…)`` (`mgc verify` passes the shipped
LWA3 and kit); without them the properties are reported *not evaluated* (skipped), with the reason.
"""
from __future__ import annotations

from typing import Iterable

from dsl.assembly import parse_symbol
from dsl.automata import words
from dsl.core import MgError, Span, error
from dsl.core import AutomatonDecl, Claim

from verify.context import Context, Unavailable, error_result, parse_bound, result, skipped_result
from verify.result import Result, Rule

MAX_ASSEMBLY_WORDS = 8
"""Most words of an automaton checked by ``collision_free`` without a bound: each word costs a full static
expansion (about 1–2 s for Fig. 8's six connections); ``check A collision_free N`` chooses N."""

MAX_WORD_LENGTH = 64
"""Longest word enumerated; an assembly of more connections than this is not a plan of the kit."""

RULES = (
    Rule("assembly.reachable", "the arm can build the assembly plan: it fits the assembly site, every screw "
                               "reaches into the bars it joins, every grasp has an IK solution within the "
                               "joint limits (mgc simulate's E805)", "check A collision_free [N]"),
    Rule("assembly.collision_free", "every placement and arm path of the assembly plan is collision-free "
                                    "(parts joined by a screw may touch)", "check A collision_free [N]"),
)


def _is_assembly(decl: AutomatonDecl, ctx: Context) -> bool:
    from verify.automata import stage

    try:
        dfa = stage(decl, "min", ctx)
    except MgError:
        return False
    if not dfa.alphabet:
        return False
    try:
        for s in dfa.alphabet:
            parse_symbol(s)
    except MgError:
        return False
    return True


def _robot_and_kit(ctx: Context):
    """The arm model and the kit geometry of the run's options; `Unavailable` (the property is not evaluated)
    when either is missing."""
    robot, kit = ctx.options.robot, ctx.options.kit
    if robot is None or kit is None:
        raise Unavailable([error("E701", "placements need the arm and the construction kit: pass "
                                         "VerifyOptions(robot=…, kit=…) (`mgc verify` passes the shipped ones)",
                                 Span.unknown(ctx.domain.source))])
    return robot, kit


def _check_words(decl: AutomatonDecl, ctx: Context, limit: int, claim: Claim | None) -> Result:
    from kinematics import Gains
    from kinematics.assembly import static_check

    from verify.automata import stage

    dfa = stage(decl, "min", ctx)
    model, kit = _robot_and_kit(ctx)
    checked, placements, paths = 0, 0, 0
    for word in words(dfa, MAX_WORD_LENGTH, limit):
        unreachable = _reach(decl, ctx, word, claim, "assembly.collision_free")
        if unreachable is not None:
            return unreachable
        report = static_check(model, kit, list(word), Gains(k_x=12.0, k_q=0.5, damping=1e-4), 0.3, 0.8)
        checked += 1
        placements += report.placements
        paths += report.paths
        if not report.free:
            first = report.findings[0]
            return result("assembly.collision_free", decl.name, False,
                          f"{decl.name}: {first} (assembly {' '.join(word)})", claim.span if claim else decl.span,
                          claim, list(word), findings=[f.to_json() for f in report.findings],
                          objects=sorted({n for f in report.findings for n in f.objects}))
    return result("assembly.collision_free", decl.name, True,
                  f"{decl.name}: {placements} placements and {paths} arm paths of {checked} assembly "
                  f"plan(s) are collision-free", claim.span if claim else decl.span, claim,
                  words=checked, placements=placements, paths=paths)


def _reach(decl: AutomatonDecl, ctx: Context, word, claim: Claim | None, rule: str) -> Result | None:
    """A failing `rule` result when the arm cannot build `word` (the reach checks `mgc simulate` makes up
    front, by the same functions), else None."""
    message, problems = ctx.memo(("reach", tuple(word)), lambda: _reach_outcome(ctx, word))
    if message is None:
        return None
    span = claim.span if claim else decl.span
    details = {"code": "E805", "parts": sorted({p.part for p in problems}),
               "joints": sorted({j for p in problems for j in p.joints}),
               "problems": [p.to_json() for p in problems]} if problems else {"code": "E805"}
    return result(rule, decl.name, False, f"{decl.name}: {message} (assembly {' '.join(word)})", span, claim,
                  list(word), **details)


def _reach_outcome(ctx: Context, word) -> tuple[str | None, tuple]:
    """(the first failure's message, every `ReachProblem`) of `word`; (None, ()) when the arm can build it.
    An assembly that fits nowhere in the site is `site_layout`'s E805 message (naming the parts), with no
    problems listed."""
    from dsl.assembly import graph_from_symbols
    from kinematics.assembly import E_REACH, loose_layout, site_layout, up_front_reach

    model, kit = _robot_and_kit(ctx)
    graph = graph_from_symbols(list(word), kit)
    try:
        layout = site_layout(graph, kit)
    except MgError as exc:
        if not all(d.code == E_REACH for d in exc.diagnostics):
            raise
        return "; ".join(d.message for d in exc.diagnostics), ()
    problems = tuple(up_front_reach(model, kit, graph, layout, loose_layout(graph, kit)))
    return (problems[0].message if problems else None), problems


def evaluate(claim: Claim, ctx: Context) -> Result | None:
    if claim.property != "collision_free":
        return None
    decl = ctx.domain.automaton_map.get(claim.subject)
    if decl is None:
        return None
    bound = parse_bound(claim.argument, MAX_ASSEMBLY_WORDS)
    if bound is None or bound < 1:
        return error_result("assembly.collision_free", claim.subject,
                            f"collision_free takes a number of words, not {claim.argument!r}", claim.span, claim)
    if not _is_assembly(decl, ctx):
        return error_result("assembly.collision_free", claim.subject,
                            f"{claim.subject} is not an assembly automaton (its symbols are not p.q-r→x.y-z)",
                            claim.span, claim)
    try:
        return _check_words(decl, ctx, bound, claim)
    except MgError as exc:  # the arm or kit not given (skipped), or an input the checks cannot decide
        return error_result("assembly.collision_free", claim.subject, exc, claim.span, claim)


def builtins(ctx: Context) -> Iterable[Result]:
    for decl in ctx.domain.automata:
        if _is_assembly(decl, ctx):
            try:
                _robot_and_kit(ctx)
            except Unavailable as exc:
                for rule in RULES:
                    yield error_result(rule.id, decl.name, exc, decl.span, None)
                return
            try:
                first = next(iter(words(_stage(decl, ctx), MAX_WORD_LENGTH, 1)), None)
                unreachable = None if first is None else _reach(decl, ctx, first, None, "assembly.reachable")
            except MgError as exc:
                yield error_result("assembly.reachable", decl.name, exc, decl.span, None)
                return
            if unreachable is not None:
                yield unreachable
                yield skipped_result("assembly.collision_free", decl.name, "the arm cannot build the assembly",
                                     decl.span, None)
                return
            if first is not None:
                yield result("assembly.reachable", decl.name, True, f"{decl.name}: every part of the assembly "
                             f"is within the arm's reach (assembly {' '.join(first)})", decl.span, None)
            try:
                yield _check_words(decl, ctx, 1, None)
            except MgError as exc:
                yield error_result("assembly.collision_free", decl.name, exc, decl.span, None)
            return


def _stage(decl: AutomatonDecl, ctx: Context):
    from verify.automata import stage

    return stage(decl, "min", ctx)
