"""`run(domain, options) -> Report`: every ``check`` claim, then the built-in properties."""
from __future__ import annotations

from typing import Sequence

from dsl.core import MgError
from dsl.core import Claim, Domain

from verify.context import Context, VerifyOptions, error_result
from verify.providers import DEFAULT_PROVIDERS, PropertyProvider
from verify.result import Report, Result, Rule

UNKNOWN_RULE = Rule("claim.unknown", "a claim whose subject or property the verifier does not know")

OPPOSITES = {"automaton.empty": "automaton.nonempty", "automaton.nonempty": "automaton.empty",
             "automaton.finite": "automaton.infinite", "automaton.infinite": "automaton.finite"}
"""Properties that contradict each other: a claim that an automaton is empty is the author's intent, and the
built-in sanity check that it is not is then dropped rather than failing the run."""


def superseded(builtin: Result, claims: Sequence[Result]) -> bool:
    """A built-in result says nothing a claim on the same subject does not already say: the claim asks for the
    same property, or for its opposite (`OPPOSITES`)."""
    return any(c.subject == builtin.subject and builtin.rule in (c.rule, OPPOSITES.get(c.rule)) for c in claims)


def _unclaimed(claim: Claim, domain: Domain) -> Result:
    kinds = []
    if domain.automata:
        kinds.append("automata: " + ", ".join(a.name for a in domain.automata))
    if domain.grammars:
        kinds.append("grammars: " + ", ".join(g.name for g in domain.grammars))
    if domain.tasks:
        kinds.append("tasks: " + ", ".join(t.name for t in domain.tasks))
    known = "; ".join(kinds) or "the domain declares no automaton, grammar or task"
    return error_result(UNKNOWN_RULE.id, claim.subject, f"no property {claim.property!r} for {claim.subject!r}: "
                                                        f"not a subject the verifier knows ({known})",
                        claim.span, claim)


def run(domain: Domain, options: VerifyOptions | None = None,
        providers: Sequence[PropertyProvider] = DEFAULT_PROVIDERS) -> Report:
    """Evaluate every claim of `domain` (in source order) and, unless ``options.builtins`` is False, every
    provider's built-in properties that no claim restates or contradicts (`superseded`); collect the artefacts
    the reports show.

    >>> from dsl.core.ir import AutomatonDecl, Claim, Domain
    >>> d = Domain("demo", automata=(AutomatonDecl("a", "regex", regex="x y*"),),
    ...            claims=(Claim("a", "infinite"),))
    >>> [(r.claim_text, r.status.value) for r in run(d).results]
    [('a infinite', 'pass'), ('a nonempty', 'pass')]
    """
    options = options or VerifyOptions()
    ctx = Context(domain, options)
    results: list[Result] = []
    for claim in domain.claims:
        for provider in providers:
            try:
                found = provider.evaluate(claim, ctx)
            except MgError as exc:
                found = error_result(f"{provider.name}.{claim.property}", claim.subject, exc, claim.span, claim)
            if found is not None:
                results.append(found)
                break
        else:
            results.append(_unclaimed(claim, domain))
    artefacts = []
    claims = tuple(results)
    for provider in providers:
        if options.builtins:
            results.extend(r for r in provider.builtins(ctx) if not superseded(r, claims))
        artefacts.extend(provider.artefacts(ctx))
    rules = tuple(r for p in providers for r in p.rules) + (UNKNOWN_RULE,)
    return Report(domain.name, domain.source, tuple(results), rules, tuple(artefacts), options.strict)
