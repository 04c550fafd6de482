"""One self-contained HTML page: summary, claims, built-in properties, automata, grammars, HTN domain.

Automata are drawn as inline SVG when Graphviz's ``dot`` is on PATH, and shown as transition tables
otherwise (and always, below the drawing). Nothing is loaded from outside the page.
"""
from __future__ import annotations

import shutil
import subprocess
from html import escape

from verify.result import Artefact, Report, Result, Status

DOT_TIMEOUT_S = 10
"""Seconds one `dot` call may take before the page falls back to a table for that automaton."""

_CSS = """
body{font-family:system-ui,sans-serif;margin:2em;max-width:70em;color:#222}
table{border-collapse:collapse;margin:.5em 0 1em}td,th{border:1px solid #bbb;padding:.2em .5em;text-align:left}
th{background:#eee}.pass{color:#175c17}.fail{color:#a11}.error{color:#a60}.skipped{color:#666}
code,pre{font-family:ui-monospace,monospace}pre{background:#f6f6f6;padding:.5em;overflow:auto}
.svg svg{max-width:100%;height:auto}
"""


def svg_of(dot_text: str) -> str | None:
    """The SVG Graphviz draws for `dot_text`, or None when `dot` is missing or fails."""
    exe = shutil.which("dot")
    if exe is None:
        return None
    try:
        done = subprocess.run([exe, "-Tsvg"], input=dot_text.encode("utf-8"), capture_output=True,
                              timeout=DOT_TIMEOUT_S, check=False)
    except (OSError, subprocess.TimeoutExpired):
        return None
    if done.returncode != 0:
        return None
    text = done.stdout.decode("utf-8", errors="replace")
    start = text.find("<svg")
    return text[start:] if start >= 0 else None


def _table(head: list[str], rows: list[list[str]]) -> str:
    out = ["<table><tr>" + "".join(f"<th>{escape(h)}</th>" for h in head) + "</tr>"]
    for row in rows:
        out.append("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def _results(results: list[Result]) -> str:
    if not results:
        return "<p>None.</p>"
    rows = []
    for r in results:
        cex = "" if r.counterexample is None or r.status is not Status.FAIL else \
            f"<code>{escape(' '.join(r.counterexample) or 'ε')}</code>"
        rows.append([f'<span class="{r.status.value}">{r.status.value}</span>', f"<code>{escape(r.claim_text)}</code>",
                     escape(r.message), cex, escape(f"{r.span.file}:{r.span.line}:{r.span.column}")])
    return _table(["status", "claim", "message", "counterexample", "where"], rows)


def _automaton(a: Artefact) -> str:
    d = a.data
    parts = [f"<h3>automaton {escape(a.name)}</h3>",
             f"<p>source: {escape(str(d.get('source')))}; NFA: {d['nfa']['states']} states, "
             f"{d['nfa']['transitions']} transitions</p>",
             f"<pre>{escape(str(d.get('regex', '')))}</pre>"]
    dfa = d.get("dfa", {})
    svg = svg_of(d["dot"]) if d.get("dot") else None
    if svg:
        parts.append(f'<div class="svg">{svg}</div>')
    if "transitions" in dfa:
        parts.append(f"<p>minimum DFA: {dfa['states']} states, start {dfa['start']}, accepting "
                     f"{escape(', '.join(map(str, dfa['accepting'])))}</p>")
        parts.append(_table(["from", "symbol", "to"], [[str(s), f"<code>{escape(sym)}</code>", str(t)]
                                                      for s, sym, t in dfa["transitions"]]))
    else:
        parts.append(f"<p>minimum DFA: {dfa.get('states')} states, {dfa.get('transitions')} transitions "
                     "(too large to list)</p>")
    return "\n".join(parts)


def _grammar(a: Artefact) -> str:
    d = a.data
    parts = [f"<h3>grammar {escape(a.name)}</h3>",
             "<pre>" + escape("\n".join(d["productions"])) + "</pre>",
             f"<p>start {escape(d['start'])}; nullable: {escape(', '.join(d['nullable']) or 'none')}</p>",
             _table(["nonterminal", "FIRST", "FOLLOW"],
                    [[f"<code>{escape(n)}</code>", escape(" ".join(d["first"][n])),
                      escape(" ".join(d["follow"][n]))] for n in d["nonterminals"]]),
             "<p>LL(1) table:</p>",
             _table(["nonterminal", "look-ahead", "production"],
                    [[f"<code>{escape(e['nonterminal'])}</code>", f"<code>{escape(e['terminal'])}</code>",
                      escape(e["production"])] for e in d["ll1_table"]])]
    if d["conflicts"]:
        parts.append("<p class=\"fail\">conflicts:</p><ul>" + "".join(
            f"<li>({escape(c['nonterminal'])}, {escape(c['terminal'])}): "
            f"{escape(' | '.join(p['text'] for p in c['productions']))}</li>" for c in d["conflicts"]) + "</ul>")
    return "\n".join(parts)


def _htn(a: Artefact) -> str:
    d = a.data
    return "\n".join([f"<h3>domain {escape(a.name)}</h3>",
                      _table(["task", "parameters", "methods"],
                             [[f"<code>{escape(t['task'])}</code>", escape(", ".join(t["params"])),
                               escape(", ".join(t["methods"]) or "none")] for t in d["tasks"]]),
                      f"<p>operators: {escape(', '.join(d['operators']))}</p>",
                      f"<p>objects: {escape(', '.join(d['objects']))}</p>"])


def render_html(report: Report) -> str:
    s = report.summary()
    claims = [r for r in report.results if r.origin == "claim"]
    builtins = [r for r in report.results if r.origin == "builtin"]
    by_kind = {k: [a for a in report.artefacts if a.kind == k] for k in ("automaton", "grammar", "htn")}
    verdict = "OK" if report.ok else "FAILED"
    body = [
        f"<h1>Verification of {escape(report.domain)}</h1>",
        '<section id="summary"><h2>Summary</h2>',
        f"<p>{escape(report.source)}: <b class=\"{'pass' if report.ok else 'fail'}\">{verdict}</b> — "
        f"{s['pass']} passed, {s['fail']} failed, {s['error']} undecided, {s['skipped']} not evaluated.</p>"
        "</section>",
        '<section id="claims"><h2>Claims</h2>', _results(claims), "</section>",
        '<section id="builtins"><h2>Built-in properties</h2>', _results(builtins), "</section>",
        '<section id="automata"><h2>Automata</h2>',
        "\n".join(_automaton(a) for a in by_kind["automaton"]) or "<p>None.</p>", "</section>",
        '<section id="grammars"><h2>Grammars</h2>',
        "\n".join(_grammar(a) for a in by_kind["grammar"]) or "<p>None.</p>", "</section>",
        '<section id="htn"><h2>HTN domain</h2>',
        "\n".join(_htn(a) for a in by_kind["htn"]) or "<p>None.</p>", "</section>",
    ]
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>mgc verify: {escape(report.domain)}</title><style>{_CSS}</style></head><body>\n"
            + "\n".join(body) + "\n</body></html>\n")
