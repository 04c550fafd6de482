"""`run(domain, options) -> Report`: every ``check`` claim, then the built-in properties."""
from __future__ import annotations

from typing import Sequence

from dsl.core import MgError
from dsl.core import Claim, Domain

from verify.context import Context, VerifyOptions, error_result
from verify.providers import DEFAULT_PROVIDERS, PropertyProvider
from verify.result import Report, Result, Rule

UNKNOWN_RULE = Rule("claim.unknown", "a claim whose subject or property the verifier does not know")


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
    provider's built-in properties; collect the artefacts the reports show.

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
    for provider in providers:
        if options.builtins:
            results.extend(provider.builtins(ctx))
        artefacts.extend(provider.artefacts(ctx))
    rules = tuple(r for p in providers for r in p.rules) + (UNKNOWN_RULE,)
    return Report(domain.name, domain.source, tuple(results), rules, tuple(artefacts), options.strict)
