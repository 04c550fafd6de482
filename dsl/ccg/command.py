"""Operator command → distinct logical forms → task networks: the translator of seed 000 (Fig. 2).

`parse_command` tokenizes the command against the domain's lexicon, fills the packed CCG chart, reads one
derivation per distinct logical form, and translates each logical form into a `TaskNetwork`
(`dsl.ccg.translate`). It never raises for bad commands: every problem is a `Diagnostic` in the result, so the
CLI can render the tokens, readings and errors together.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Mapping

from dsl.core import Category
from dsl.core import Diagnostic, MgError, Span, error
from dsl.core import Domain
from dsl.core import Term, format_term, normalize_lf
from dsl.core import TaskNetwork
from dsl.ccg.translate import Ambiguity, translate

from dsl.ccg.chart import (MAX_CHART_ITEMS, MAX_DERIVATIONS, MAX_LF_SIZE, Derivation, Entry, Forest, build_chart,
                    fragments, postorder, too_many_derivations)
from dsl.ccg.render import paraphrase
from dsl.ccg.rules import Sign, raise_targets
from dsl.ccg.tokenize import COMMAND_FILE, Token, tokenize
from dsl.ccg.unify import normal_category

START = "S"
"""The category of a complete command."""


@dataclass(frozen=True)
class ChartParse:
    """Tokens, the packed chart, and the logical forms of the complete parses with one derivation each
    (and their number); `entries[n]` are the complete chart entries of reading n."""

    tokens: tuple[Token, ...]
    forest: Forest
    readings: tuple[tuple[Term, Derivation, int], ...]
    entries: tuple[tuple[Entry, ...], ...] = ()


@dataclass(frozen=True)
class Reading:
    """One distinct logical form: a derivation of it, how many normal-form derivations it has, its network, and
    the definite noun phrases that several objects satisfy (`Ambiguity`; each is also an E605 in `errors`)."""

    lf: Term
    derivation: Derivation
    derivation_count: int
    paraphrase: str
    network: TaskNetwork | None
    errors: tuple[Diagnostic, ...] = ()
    derivations: tuple[Derivation, ...] = ()
    ambiguities: tuple[Ambiguity, ...] = ()


@dataclass(frozen=True)
class CommandParse:
    """What `parse_command` found; `selected` indexes `readings` when exactly one reading was chosen."""

    text: str
    tokens: tuple[Token, ...]
    readings: tuple[Reading, ...]
    errors: tuple[Diagnostic, ...]
    chart_items: int = 0
    selected: int | None = None

    @property
    def ok(self) -> bool:
        return not self.errors and self.selected is not None

    @property
    def network(self) -> TaskNetwork | None:
        return None if self.selected is None else self.readings[self.selected].network


def lexical_signs(domain: Domain) -> dict[str, list[Sign]]:
    """Phrase → its signs (category and normalized λ-term), duplicates removed, lexicon order kept."""
    table: dict[str, list[Sign]] = {}
    for entry in domain.lexicon:
        sign = Sign(normal_category(entry.category), normalize_lf(entry.semantics))
        signs = table.setdefault(entry.text.lower(), [])
        if sign not in signs:
            signs.append(sign)
    return table


def command_span(text: str) -> Span:
    return Span(COMMAND_FILE, 1, 1, 1, max(2, len(text) + 1))


def parse_chart(domain: Domain, text: str, max_chart_items: int = MAX_CHART_ITEMS,
                start: str = START, prune: bool = True, max_lf_size: int = MAX_LF_SIZE) -> ChartParse:
    """Tokenize and chart-parse `text`; MgError for unknown words (E601) or no complete parse (E602)."""
    table = domain.memo("ccg.lexical_signs", lexical_signs)   # normalizing every entry's λ-term is most of a parse
    tokens = tokenize(text, [tuple(p.split(" ")) for p in table])
    targets = raise_targets([e.category for e in domain.lexicon], domain.raisable)
    forest = build_chart([table[t.phrase] for t in tokens], targets, max_chart_items, prune=prune,
                         max_lf_size=max_lf_size)
    complete = forest.complete(start)
    if not complete:
        raise MgError(_no_parse(forest, tokens, text, start))
    by_lf: dict[object, list[Entry]] = {}  # S and S[f] entries with one meaning are one reading
    for e in complete:
        by_lf.setdefault(e.lf, []).append(e)
    readings = tuple((es[0].logical_form, forest.derivation(es[0]), sum(forest.count(e) for e in es))
                     for es in by_lf.values())
    return ChartParse(tokens, forest, readings, tuple(tuple(es) for es in by_lf.values()))


def _no_parse(forest: Forest, tokens: tuple[Token, ...], text: str, start: str) -> Diagnostic:
    pieces = fragments(forest)

    def words(i: int, j: int) -> str:
        return " ".join(t.text for t in tokens[i:j])

    def cats(cs: list[Category]) -> str:
        shown = ", ".join(str(c) for c in cs[:4])
        return shown + (f" (and {len(cs) - 4} more)" if len(cs) > 4 else "")

    notes = [f"'{words(i, j)}' parses as {cats(cs)}" for i, j, cs in pieces]
    if len(pieces) == 1:
        span = command_span(text)
        message = f"no complete parse: the whole command parses as {cats(pieces[0][2])}, not {start}"
    else:
        (i, k, _), (_, j, _) = pieces[0], pieces[1]
        first = tokens[k]
        span = Span(COMMAND_FILE, 1, first.column, 1, first.end_column)
        message = (f"no complete parse: no combinator joins '{words(i, k)}' with '{words(k, j)}' "
                   f"(column {first.column})")
        notes.extend(f"combination fails between '{words(a, b)}' and '{words(b, c)}'"
                     for (a, b, _), (_, c, _) in zip(pieces[1:], pieces[2:]))
    return error("E602", message, span, *notes)


def _phrases(d: Derivation, tokens: tuple[Token, ...]) -> dict[Term, tuple[str, Span]]:
    """Sub-term → the smallest constituent of the derivation with that meaning, as (words, span)."""
    out: dict[Term, tuple[str, Span]] = {}
    for node in postorder(d):
        if node.lf not in out:
            first, last = tokens[node.start], tokens[node.end - 1]
            out[node.lf] = (" ".join(t.text for t in tokens[node.start:node.end]),
                            Span(COMMAND_FILE, 1, first.column, 1, last.end_column))
    return out


def parse_command(domain: Domain, text: str, *, reading: int | None = None, all_derivations: bool = False,
                  max_chart_items: int = MAX_CHART_ITEMS, max_derivations: int = MAX_DERIVATIONS,
                  start: str = START, max_lf_size: int = MAX_LF_SIZE,
                  referents: Mapping[int, str] | None = None) -> CommandParse:
    """Parse an operator command into its distinct readings, each with a task network.

    `reading` (1-based) chooses among several readings; with one reading it is chosen by itself. Several
    readings and no `reading` is error E603 listing each with a paraphrase. `referents` (the start column of an
    ambiguous definite noun phrase → the object meant, see `Reading.ambiguities`) settles noun phrases.
    """
    span = command_span(text)
    try:
        chart = parse_chart(domain, text, max_chart_items, start, max_lf_size=max_lf_size)
    except MgError as exc:  # a limit of the whole parse (E607, E614) is located at the whole command
        located = tuple(replace(d, span=span) if d.span.file == "<unknown>" else d for d in exc.diagnostics)
        return CommandParse(text, _tokens_or_empty(domain, text), (), located)
    readings = []
    for (lf, derivation, count), entries in zip(chart.readings, chart.entries):
        all_of = ()
        if all_derivations:
            if count > max_derivations:
                limit = too_many_derivations(count, max_derivations)
                return CommandParse(text, chart.tokens, (), tuple(limit.diagnostics), chart.forest.items)
            all_of = tuple(d for e in entries for d in chart.forest.derivations(e, max_derivations))
        found = translate(domain, lf, _phrases(derivation, chart.tokens), span, referents)
        readings.append(Reading(lf, derivation, count, paraphrase(derivation, chart.tokens, start), found.network,
                                found.problems, all_of, found.ambiguities))
    items = chart.forest.items
    if reading is not None:
        if not 1 <= reading <= len(readings):
            return CommandParse(text, chart.tokens, tuple(readings), (error(
                "E609", f"--reading {reading} is out of range: the command has {len(readings)} reading(s)",
                span),), items)
        chosen = readings[reading - 1]
        return CommandParse(text, chart.tokens, (chosen,), chosen.errors, items, 0)
    if len(readings) == 1:
        return CommandParse(text, chart.tokens, tuple(readings), readings[0].errors, items, 0)
    notes = [f"reading {n}: {r.paraphrase} := {format_term(r.lf)}"
             + ("" if r.network is not None else f" (does not translate: {r.errors[0].message})")
             for n, r in enumerate(readings, start=1)]
    notes.append("choose one with --reading N")
    return CommandParse(text, chart.tokens, tuple(readings), (error(
        "E603", f"the command has {len(readings)} distinct readings", span, *notes),), items)


def _tokens_or_empty(domain: Domain, text: str) -> tuple[Token, ...]:
    try:
        return tokenize(text, [tuple(p.split(" ")) for p in domain.memo("ccg.lexical_signs", lexical_signs)])
    except MgError:
        return ()

