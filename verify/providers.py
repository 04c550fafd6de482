"""Property providers: the verifier's extension point.

A `PropertyProvider` contributes rules (for reports and SARIF), an evaluator of ``check`` claims (returning
None for claims about subjects it does not know), built-in properties evaluated on every run, and artefacts
shown in the HTML report. `DEFAULT_PROVIDERS` lists the ones `verify.run` uses; a new family of properties
(for example collision-free placements from the simulation work) is a new provider appended to that tuple,
or passed to ``verify.run(domain, options, providers=...)``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterable

from dsl.core import Claim

from verify import automata, grammars, htn, placements
from verify.context import Context
from verify.result import Artefact, Result, Rule


def _none(_ctx: Context) -> Iterable:
    return ()


@dataclass(frozen=True)
class PropertyProvider:
    """One family of properties. `evaluate(claim, ctx)` returns None when the claim is not its business."""

    name: str
    rules: tuple[Rule, ...]
    evaluate: Callable[[Claim, Context], Result | None]
    builtins: Callable[[Context], Iterable[Result]] = _none
    artefacts: Callable[[Context], Iterable[Artefact]] = _none


AUTOMATA = PropertyProvider("automata", automata.RULES, automata.evaluate, automata.builtins, automata.artefacts)
GRAMMARS = PropertyProvider("grammars", grammars.RULES, grammars.evaluate, grammars.builtins, grammars.artefacts)
HTN = PropertyProvider("htn", htn.RULES, htn.evaluate, htn.builtins, htn.artefacts)

PLACEMENTS = PropertyProvider("placements", placements.RULES, placements.evaluate, placements.builtins)

DEFAULT_PROVIDERS: tuple[PropertyProvider, ...] = (PLACEMENTS, AUTOMATA, GRAMMARS, HTN)
"""The providers `verify.run` consults, in order (the first that accepts a claim evaluates it). PLACEMENTS
comes first because it accepts only ``collision_free`` claims, whose subjects are automata (AUTOMATA would
report the word as unknown)."""
