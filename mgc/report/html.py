"""The demo's report as one self-contained HTML page: no script, no external file, every image inline.

Sections (each an ``<section id=…>``): ``summary`` (every stage with its status), ``derivation`` (the CCG
derivation, λ-term and task network), ``plan`` (the decomposition tree), ``recognition`` (the recognizer's
report after every executed action), ``trajectory`` (joints and TCP over time), ``vision`` (the strings
read from the recordings), ``dfa`` (regex, NFA, the minimum DFA drawn and as a table), ``verification``
(every property of both files), ``assembly`` (the reenacted assembly from above), ``files`` (a link to every
file the demo wrote, by stage). A section whose stage did not run says so and why. Paths are shown and linked
relative to the report's folder (the page and its files move together); a file outside it (a shipped
grammar) is shown by its name.
"""
from __future__ import annotations

import base64
import os
from html import escape
from pathlib import Path

SECTIONS = ("summary", "derivation", "plan", "recognition", "trajectory", "vision", "dfa", "verification",
            "assembly", "files")
"""The ids of the page's sections, in order (tests check that each is there)."""

STYLE = """
body{font:14px/1.45 system-ui,sans-serif;max-width:1100px;margin:1.5em auto;padding:0 1em;color:#222}
h1{font-size:1.6em;margin-bottom:.2em} h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}
table{border-collapse:collapse;margin:.5em 0} td,th{border:1px solid #ddd;padding:3px 8px;text-align:left;
vertical-align:top} th{background:#f4f4f4} pre{background:#f7f7f7;padding:.6em;overflow-x:auto;font-size:12px}
.ok{color:#107010;font-weight:600} .failed{color:#b00020;font-weight:600} .skipped{color:#886600;font-weight:600}
.pass{color:#107010} .fail,.failure{color:#b00020} .error{color:#b00020} .warning{color:#886600}
.muted{color:#777}
img{max-width:100%;border:1px solid #eee} svg.dfa{max-width:100%;height:auto;font:10px sans-serif}
svg.dfa text.state{font-size:11px;font-weight:600} ul.tree{margin:.2em 0} .sent{font-style:italic}
"""


def _relative(path: str, out: Path | None) -> str | None:
    """`path` relative to the report's folder `out` (POSIX), or None when it lies outside."""
    if out is None:
        return None
    try:
        p, base = Path(path).resolve(), out.resolve()
        return p.relative_to(base).as_posix() if p.is_relative_to(base) else None
    except (OSError, ValueError):
        return None


def _shown(path: str, out: Path | None) -> str:
    """`path` as the page shows it: relative to the report's folder, or its name when it lies outside."""
    return _relative(path, out) or Path(path).name


def _link(path: str, out: Path | None) -> str:
    """A relative link to a file inside the report's folder; the name of one outside it."""
    rel = _relative(path, out)
    return f'<a href="{escape(rel)}">{escape(rel)}</a>' if rel else f"<code>{escape(Path(path).name)}</code>"


def _files(summary: dict, out: Path | None) -> str:
    rows = []
    for stage in summary["stages"]:
        files = stage.get("files")
        for key, value in (files.items() if isinstance(files, dict) else ()):
            for path in (value if isinstance(value, list) else [value]):
                if isinstance(path, str):
                    rows.append([escape(stage["name"]), escape(key), _link(path, out)])
    for key, path in summary.get("files", {}).items():
        rows.append(["report", escape(key), _link(path, out)])
    return _table(["stage", "file", "path (relative to this page)"], rows) if rows else "<p>None.</p>"


def _status(status: str) -> str:
    return f'<span class="{escape(status)}">{escape(status)}</span>'


def _png(path: str | None, alt: str) -> str:
    if not path or not Path(path).is_file():
        return f'<p class="muted">({escape(alt)}: no image)</p>'
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return f'<img alt="{escape(alt)}" src="data:image/png;base64,{data}">'


def _report_folder(summary: dict) -> Path | None:
    """The folder of the report page (links and shown paths are relative to it)."""
    report = summary.get("files", {}).get("report")
    return Path(report).parent if report else None


def _replay(path: str | None, summary: dict) -> str:
    """A link to a run's 3D replay (replay.html beside its outputs), relative to the report's folder, and the
    command that serves it, run from that folder."""
    if not path or not Path(path).is_file():
        return ""
    out = _report_folder(summary)
    rel = _relative(path, out)
    if rel is None:
        return f'<p>3D replay: <code>{escape(Path(path).name)}</code> (outside this report\'s folder).</p>'
    folder = Path(rel).parent.as_posix()
    return (f'<p><a href="{escape(rel)}">3D replay</a> of the arm (opens offline in a browser; '
            f'<code>mgc replay {escape(folder)}</code>, run in this page\'s folder, serves it).</p>')


def _table(head: list[str], rows: list[list[str]]) -> str:
    """A table; cells are HTML already escaped by the caller."""
    return ("<table><tr>" + "".join(f"<th>{escape(h)}</th>" for h in head) + "</tr>"
            + "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows) + "</table>")


def _stage(summary: dict, name: str) -> dict:
    return next((s for s in summary["stages"] if s["name"] == name), {"status": "skipped", "message": None})


def _not_run(stage: dict) -> str:
    return f'<p>{_status(stage["status"])} <span class="muted">{escape(stage.get("message") or "")}</span></p>'


def _tree(nodes: list[dict], plan: list[dict]) -> str:
    """The decomposition tree as nested lists (built on an explicit stack: recursive plans nest deeply)."""
    out: list[str] = ["<ul class='tree'>"]
    todo: list = [None] + [n for n in reversed(nodes)]       # None closes a list
    while todo:
        n = todo.pop()
        if n is None:
            out.append("</ul>")
            continue
        if isinstance(n, str):
            out.append(n)
            continue
        args = ", ".join(n["args"])
        head = f"<li><b>{escape(n['label'])}</b>: {escape(n['task'])}({escape(args)}) "
        if "step" in n:
            out.append(head + f"<span class='muted'>step {n['step'] + 1}</span></li>")
        else:
            out.append(head + f"<span class='muted'>by {escape(n['method'])}</span><ul class='tree'>")
            todo.extend(["</li>", None] + list(reversed(n["children"])))
    return "".join(out)


def _summary(summary: dict) -> str:
    rows = [[escape(s["part"]), escape(s["title"]), _status(s["status"]), f"{s['seconds']:.1f} s",
             escape(s.get("message") or "")] for s in summary["stages"]]
    verdict = "every stage succeeded" if summary["ok"] else "some stages failed or were skipped"
    return (f"<p>{_status('ok' if summary['ok'] else 'failed')} — {verdict}, in {summary['seconds']:.1f} s "
            f"(recordings with {summary['frames']} frames per phase of each move).</p>"
            + _table(["part", "stage", "status", "time", "message"], rows))


def _derivation(summary: dict, results: dict, out: Path | None = None) -> str:
    stage = _stage(summary, "command")
    if "command" not in results:
        return _not_run(stage)
    doc = results["command"]["_document"]
    tasks = "; ".join(f"{t['id']}: {t['task']}({', '.join(t['args'])})" for t in doc["task_network"]["tasks"])
    order = ", ".join(f"{a} &lt; {b}" for a, b in doc["task_network"]["order"]) or "none"
    return (f"<p>Command: <b>{escape(doc['command'])}</b> ({escape(_shown(doc['file'], out))}), "
            f"{doc['readings']} distinct reading(s).</p><pre>{escape(doc['derivation_text'])}</pre>"
            f"<p>λ-term: <code>{escape(doc['logical_form'])}</code></p>"
            f"<p>Task network: {escape(tasks)}; order: {order}</p>")


def _plan(summary: dict, results: dict) -> str:
    if "plan" not in results:
        return _not_run(_stage(summary, "plan"))
    doc = results["plan"]["_document"]
    steps = "".join(f"<li>{escape(a['action'])}({escape(', '.join(a['args']))})</li>" for a in doc["plan"])
    return (f"<p>{len(doc['plan'])} actions, verified by the plan checker: "
            f"{_status('ok' if doc['verified'] else 'failed')}</p><ol>{steps}</ol>"
            f"<p>Decomposition tree:</p>{_tree(doc['tree'], doc['plan'])}")


def _recognition(summary: dict, results: dict) -> str:
    stage = _stage(summary, "execution")
    data = results.get("execution") or {}
    timeline = data.get("_timeline")
    if timeline is None:
        return _not_run(stage)
    rows = [[str(i), escape(t["action"]), f"{t['start']:.2f}–{t['end']:.2f} s", _status(t["outcome"]) if
             t["outcome"] != "ok" else _status("ok"), "<br>".join(f"<span class='sent'>{escape(s)}</span>"
                                                                   for s in t["sentences"]),
             escape(", ".join(t["completed"]) or "—"), escape(", ".join(t["pending"]) or "—")]
            for i, t in enumerate(timeline, start=1)]
    return (f"<p>After every executed primitive the recognizer says, in the domain's controlled language, what "
            f"it has seen done and what remains. Collisions: {data['collisions']}; recognized: "
            f"{escape(', '.join(data['recognized']) or 'no goal')}.</p>"
            + _table(["#", "executed", "time", "outcome", "report", "completed", "pending"], rows))


def _trajectory(summary: dict, results: dict) -> str:
    data = results.get("execution")
    if data is None:
        return _not_run(_stage(summary, "execution"))
    return (f"<p>{data['executed']} actions in {data['duration']:.2f} s simulated at 100 Hz on the 7-DOF arm.</p>"
            + _png(data["files"].get("plot"), "joint angles and TCP position over time")
            + _replay(data["files"].get("replay"), summary))


def _vision(summary: dict, results: dict) -> str:
    data = results.get("vision")
    if data is None:
        return _not_run(_stage(summary, "vision"))
    rec = results["recordings"]
    frames = rec.get("frames") or [None] * len(data["strings"])
    rows = [[str(i), escape(Path(p).name), str(f or "—"), escape(" ".join(s))]
            for i, (p, f, s) in enumerate(zip(rec["paths"], frames, data["strings"]), start=1)]
    return (f"<p>{data['frames']} frames read at {data['fps']} frames/s"
            + (", every string equal to the demonstrated one" if data.get("matches_truth") else "") + ".</p>"
            + _table(["#", "recording", "frames", "connection symbols"], rows))


def _dfa(summary: dict, results: dict) -> str:
    data = results.get("learning")
    if data is None:
        return _not_run(_stage(summary, "learning"))
    rows = [[str(s), escape(sym), str(d)] for s, sym, d in data["_edges"]]
    expected = (f" (Fig. 11: {data['expected']['states']} states, {data['expected']['transitions']} transitions)"
                if data.get("expected") else "")
    return (f"<p>{data['demonstrations']} demonstrations over {data['alphabet']} symbols → union regex → "
            f"Thompson NFA of {data['nfa']['states']} states → subset construction {data['subset']['states']} "
            f"states → minimum DFA (Brzozowski) of <b>{data['dfa']['states']} states, "
            f"{data['dfa']['transitions']} transitions</b>{expected}.</p>"
            f"<details><summary>regex</summary><pre>{escape(data['regex'])}</pre></details>"
            f"<div>{data['_svg']}</div><details><summary>transition table</summary>"
            + _table(["from", "symbol", "to"], rows) + "</details>")


def _verification(summary: dict, results: dict) -> str:
    data = results.get("verification")
    if data is None:
        return _not_run(_stage(summary, "verification"))
    parts = []
    for name, rows in data["_rows"].items():
        s = rows["summary"]
        parts.append(f"<h3>{escape(Path(rows['file']).name)} — {'OK' if rows['ok'] else 'FAILED'}: {s['pass']} "
                     f"pass, {s['fail']} fail, {s['error']} undecided, {s['skipped']} skipped</h3>")
        parts.append(_table(["property", "subject", "origin", "verdict", "message"],
                            [[escape(r["rule"]), escape(r["subject"]), escape(r["origin"]),
                              f"<span class='{escape(r.get('verdict', r['status']))}'>"
                              f"{escape(r.get('verdict', r['status']))}</span>",
                              escape(r["message"])] for r in rows["results"]]))
    if data.get("learned_equals_fig8") is not None:
        parts.append(f"<p>The learned automaton accepts exactly Fig. 8's language: "
                     f"{_status('ok' if data['learned_equals_fig8'] else 'failed')}</p>")
    return "".join(parts)


def _assembly(summary: dict, results: dict) -> str:
    data = results.get("reenactment")
    stage = _stage(summary, "reenactment")
    if data is None:
        return _not_run(stage)
    s = data["_summary"]
    rows = [[escape(c["symbol"]), f"{c['position_error_mm']:.2f}", f"{c['angle_error_deg']:.2f}",
             _status("ok" if c["ok"] else "failed")] for c in s["connections"]]
    return (f"<p>String {escape(' '.join(s['string']))}: {escape(s['status'])}, graph matches the demonstration: "
            f"{_status('ok' if s['graph_matches'] else 'failed')}, collisions: {len(s['collisions'])}, "
            f"{s['placements_checked']} placements and {s['paths_checked']} arm paths checked collision-free, "
            f"{s['sim_time']:.1f} s simulated.</p>"
            + _png(s["files"].get("plot"), "the reenacted assembly from above")
            + _replay(s["files"].get("replay"), summary)
            + _table(["connection", "position error (mm)", "angle error (°)", "within 2 mm, 2°"], rows))


def render_page(summary: dict, results: dict) -> str:
    """The whole page from the demo's summary and the stages' results (`mgc.demo.DemoContext.results`)."""
    out = _report_folder(summary)
    titles = {"summary": "Summary", "derivation": "1. The operator's command: CCG derivation and λ-term",
              "plan": "2. The HTN plan", "recognition": "3. Execution and the recognizer's running report",
              "trajectory": "4. Trajectory of the arm", "vision": "5. Demonstrations read from RGBD recordings",
              "dfa": "6. The learned task automaton", "verification": "7. Verification",
              "assembly": "8. The arm reenacts the assembly", "files": "Files"}
    render = {"summary": lambda: _summary(summary), "derivation": lambda: _derivation(summary, results, out),
              "files": lambda: _files(summary, out),
              "plan": lambda: _plan(summary, results), "recognition": lambda: _recognition(summary, results),
              "trajectory": lambda: _trajectory(summary, results), "vision": lambda: _vision(summary, results),
              "dfa": lambda: _dfa(summary, results), "verification": lambda: _verification(summary, results),
              "assembly": lambda: _assembly(summary, results)}
    body = "".join(f'<section id="{name}"><h2>{escape(titles[name])}</h2>{render[name]()}</section>'
                   for name in SECTIONS)
    return ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>mgc demo report</title>"
            f"<style>{STYLE}</style></head><body><h1>mgc demo</h1><p class='muted'>Seed 000 (teleoperation: "
            "command → plan → execution → recognition) and seed 001 (assembly: demonstrations → vision → "
            "automaton → verification → reenactment) on the shipped grammars.</p>" + body + "</body></html>\n")
