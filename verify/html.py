"""One self-contained HTML page: the verdict, claims and built-in properties (failures first, then warnings,
then passes), automata, grammars, HTN domain.

Every result is marked as it counts for the run (`Report.verdict`: pass, failure, warning), the same as the
text and SARIF reports. A counterexample is shown with the states it goes through: for a word, the run of the
subject's minimum DFA (state by state, and where it gets stuck); for a plan, the facts each action adds and
deletes. Automata are drawn as inline SVG — Graphviz's ``dot`` when it is on PATH, else the built-in layered
drawing (`verify.drawing`) — above their transition tables. Long regular expressions and words wrap. Nothing
is loaded from outside the page.
"""
from __future__ import annotations

from html import escape

from verify.drawing import automaton_svg
from verify.result import Artefact, Report, Result, Status

_CSS = """
body{font-family:system-ui,sans-serif;margin:2em;max-width:70em;color:#222}
table{border-collapse:collapse;margin:.5em 0 1em;max-width:100%}
td,th{border:1px solid #bbb;padding:.2em .5em;text-align:left;vertical-align:top;overflow-wrap:anywhere}
th{background:#eee;white-space:nowrap}.pass{color:#175c17}.failure{color:#a11;font-weight:bold}.warning{color:#a60}
code,pre{font-family:ui-monospace,monospace}
pre{background:#f6f6f6;padding:.5em;white-space:pre-wrap;overflow-wrap:anywhere;max-height:20em;overflow:auto}
.svg{overflow-x:auto}.svg svg{max-width:100%;height:auto}
ol.run{margin:.2em 0;padding-left:1.5em}ol.run li{margin:.1em 0}.stuck{color:#a11}
"""

_MARK = {"pass": "pass", "failure": "FAIL", "warning": "warning"}


def _table(head: list[str], rows: list[list[str]]) -> str:
    out = ["<table><tr>" + "".join(f"<th>{escape(h)}</th>" for h in head) + "</tr>"]
    for row in rows:
        out.append("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def _dfa_run(dfa: dict, word: tuple[str, ...], name: str) -> str:
    """The run of the minimum DFA on `word`: each state with the symbol read, and where it is stuck or ends."""
    table: dict[tuple[int, str], int] = {(s, sym): t for s, sym, t in dfa.get("transitions", ())}
    accepting = set(dfa.get("accepting", ()))
    q = dfa.get("start", 0)
    steps = [f"<li>state {q} (start of the minimum DFA of {escape(name)})</li>"]
    for sym in word:
        nxt = table.get((q, sym))
        if nxt is None:
            steps.append(f'<li class="stuck">no move on <code>{escape(sym)}</code> from state {q}: rejected '
                         "here</li>")
            return f'<ol class="run">{"".join(steps)}</ol>'
        q = nxt
        steps.append(f"<li><code>{escape(sym)}</code> → state {q}</li>")
    steps.append(f"<li>ends in state {q}: {'accepting' if q in accepting else 'not accepting'}</li>")
    return f'<ol class="run">{"".join(steps)}</ol>'


def _plan_run(trace: list[dict]) -> str:
    """A plan with the facts each action adds (+) and deletes (−)."""
    items = []
    for step in trace:
        change = [f"+{a}" for a in step.get("add", ())] + [f"−{d}" for d in step.get("del", ())]
        items.append(f"<li><code>{escape(step['action'])}</code>"
                     + (f": {escape(', '.join(change))}" if change else "") + "</li>")
    return f'<ol class="run">{"".join(items)}</ol>'


def _evidence(r: Result, automata: dict[str, dict]) -> str:
    if r.counterexample is None or r.status is not Status.FAIL:
        return ""
    word = tuple(r.counterexample)
    shown = f"<code>{escape(' '.join(word) or 'ε')}</code>"
    trace = r.details.get("trace") if isinstance(r.details, dict) or hasattr(r.details, "get") else None
    if trace:
        return shown + _plan_run(trace)
    dfa = automata.get(r.subject)
    if dfa and "transitions" in dfa:
        return shown + _dfa_run(dfa, word, r.subject)
    return shown


def _results(report: Report, results: list[Result], automata: dict[str, dict]) -> str:
    if not results:
        return "<p>None.</p>"
    rank = {"failure": 0, "warning": 1, "pass": 2}
    rows = []
    for r in sorted(results, key=lambda x: rank[report.verdict(x)]):
        verdict = report.verdict(r)
        status = "" if r.status in (Status.PASS, Status.FAIL) else f" ({r.status.value})"
        rows.append([f'<span class="{verdict}">{_MARK[verdict]}</span>{escape(status)}',
                     f"<code>{escape(r.claim_text)}</code>", escape(r.message), _evidence(r, automata),
                     escape(f"{r.span.file}:{r.span.line}:{r.span.column}")])
    return _table(["verdict", "claim", "message", "counterexample", "where"], rows)


def _automaton(a: Artefact, graphviz: bool = True) -> str:
    d = a.data
    parts = [f"<h3>automaton {escape(a.name)}</h3>",
             f"<p>source: {escape(str(d.get('source')))}; NFA: {d['nfa']['states']} states, "
             f"{d['nfa']['transitions']} transitions</p>",
             f"<pre>{escape(str(d.get('regex', '')))}</pre>"]
    dfa = d.get("dfa", {})
    if "transitions" in dfa:
        svg = automaton_svg(dfa["states"], dfa["start"], dfa["accepting"], [tuple(t) for t in dfa["transitions"]],
                            a.name, dot_text=d.get("dot"), graphviz=graphviz)
        parts.append(f'<div class="svg">{svg}</div>')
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


def render_html(report: Report, graphviz: bool = True) -> str:
    """The page; `graphviz` False draws automata with the built-in drawing even where ``dot`` is installed."""
    s = report.summary()
    claims = [r for r in report.results if r.origin == "claim"]
    builtins = [r for r in report.results if r.origin == "builtin"]
    by_kind = {k: [a for a in report.artefacts if a.kind == k] for k in ("automaton", "grammar", "htn")}
    automata = {a.name: dict(a.data.get("dfa", {})) for a in by_kind["automaton"]}
    failures = report.failures
    body = [
        f"<h1>Verification of {escape(report.domain)}</h1>",
        '<section id="summary"><h2>Summary</h2>',
        f"<p>{escape(report.source)}: <b class=\"{'pass' if report.ok else 'failure'}\">"
        f"{escape(report.headline())}</b> — {s['pass']} passed, {s['fail']} failed, {s['error']} undecided, "
        f"{s['skipped']} not evaluated.</p>",
        ("<ul>" + "".join(f'<li class="failure">{escape(r.claim_text)} — '
                          f"{escape(f'{r.span.file}:{r.span.line}:{r.span.column}')}</li>" for r in failures)
         + "</ul>") if failures else "",
        "</section>",
        '<section id="claims"><h2>Claims</h2>', _results(report, claims, automata), "</section>",
        '<section id="builtins"><h2>Built-in properties</h2>', _results(report, builtins, automata), "</section>",
        '<section id="automata"><h2>Automata</h2>',
        "\n".join(_automaton(a, graphviz) for a in by_kind["automaton"]) or "<p>None.</p>", "</section>",
        '<section id="grammars"><h2>Grammars</h2>',
        "\n".join(_grammar(a) for a in by_kind["grammar"]) or "<p>None.</p>", "</section>",
        '<section id="htn"><h2>HTN domain</h2>',
        "\n".join(_htn(a) for a in by_kind["htn"]) or "<p>None.</p>", "</section>",
    ]
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            "<meta name=\"viewport\" content=\"width=device-width\">"
            f"<title>mgc verify: {escape(report.domain)}</title><style>{_CSS}</style></head><body>\n"
            + "\n".join(body) + "\n</body></html>\n")
