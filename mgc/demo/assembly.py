"""Stage 2 of `mgc demo`: assembly transfer (seed 001) on ``grammars/assembly.mg``.

``recordings``: synthetic RGBD recordings of the three Fig. 8 demonstrations (`vision.synthesize`) into
``DIR/assembly/recordings/`` — or the recordings given with ``--recording``;
``vision``: recordings → connection symbols (`vision.symbols_from_recordings`), checked against the truth;
``learning``: strings → union regex → Thompson NFA → minimum DFA by Brzozowski's double reversal
(`dsl.learn.seed_stages`), written as ``learned.mg``; Fig. 8 must give 11 states and 12 transitions;
``verification``: `verify.run` on the learned automaton and on ``assembly.mg`` (its claims and Motion
Grammars), and the learned language against Fig. 8's automaton;
``reenactment``: the arm reenacts a string of the learned automaton through the pick-and-place Motion Grammar
with FCL-checked placements (`mgc.simulate.simulate`); the final connection graph must match.
"""
from __future__ import annotations

from pathlib import Path

import verify
from dsl import load
from dsl.automata import equivalent, format_regex
from dsl.learn import automaton_dfa, mg_document, read_demonstrations, seed_stages

from mgc import shipped
from mgc.demo.context import DemoContext, StageFailed
from mgc.output import atomic_write, ensure_folder
from mgc.report import dfa_svg
from mgc.simulate import simulate

GRAMMAR = "assembly.mg"
DEMONSTRATIONS = ("demos", "fig8.txt")
FIG8_DFA = (11, 12)
"""States and transitions of the trim minimum DFA of Fig. 8's three demonstrations (Fig. 11)."""


def stage_recordings(ctx: DemoContext) -> dict:
    given = ctx.options.recordings
    demos = [list(w) for w in read_demonstrations(ctx.options.grammar(*DEMONSTRATIONS))]
    if given:
        missing = [str(p) for p in given if not Path(p).is_file()]
        if missing:
            raise StageFailed(f"no such recording: {', '.join(missing)}")
        return {"synthesized": False, "paths": [str(p) for p in given], "truth": None, "frames": None,
                "files": {"recordings": [str(p) for p in given]}}
    n = ctx.options.frames
    folder = ctx.out / "assembly" / "recordings"
    ensure_folder(folder)
    jobs = [(word, str(folder / f"demo{i}.npz"), i, n) for i, word in enumerate(demos)]
    bar = ctx.progress.bar("synthesizing recordings")
    bar(0, len(jobs), "")
    summaries: dict[int, tuple] = {}
    # one after another: in worker processes (spawned, as vision's) it was slower on a loaded 2-core machine
    for i, job in enumerate(jobs):
        summaries[i] = synthesize_demonstration(*job)
        bar(len(summaries), len(jobs), Path(job[1]).name)
    paths, frames = [], []
    for i, word in enumerate(demos):
        symbols, count = summaries[i]
        if list(symbols) != word:
            raise StageFailed(f"the generator's ground truth {list(symbols)} differs from "
                              f"demonstration {i + 1} {word}")
        paths.append(jobs[i][1])
        frames.append(count)
    return {"synthesized": True, "paths": paths, "truth": demos, "frames": frames,
            "frames_per_phase": n, "files": {"recordings": paths}}


def synthesize_demonstration(word: list[str], path: str, seed: int, frames: int) -> tuple[tuple[str, ...], int]:
    """One synthetic recording of `word` (`frames` per phase of each move); its ground truth and length."""
    import vision

    options = vision.ScriptOptions(seed=seed, start_frames=frames, approach_frames=frames, carry_frames=frames,
                                   retract_frames=frames, idle_frames=frames)
    summary = vision.synthesize(word, path, seed=seed, options=options, kit=shipped.kit())
    return tuple(summary.symbols), summary.frames


def stage_vision(ctx: DemoContext) -> dict:
    from vision import symbols_from_recordings

    rec = ctx.results["recordings"]
    bar = ctx.progress.bar("reading the recordings")
    bar(0, len(rec["paths"]), "")
    results = symbols_from_recordings(rec["paths"], jobs=ctx.options.jobs, kit=shipped.kit(),
                                      progress=lambda path, done, total: bar(done, total, Path(path).name))
    strings = [list(r.symbols) for r in results]
    document = [r.to_json() for r in results]
    target = ctx.write_json("assembly/vision.json", document)
    data = {"strings": strings, "frames": sum(r.frames for r in results),
            "fps": round(sum(r.frames for r in results) / max(sum(r.seconds for r in results), 1e-9), 1),
            "files": {"vision": target},
            "_details": [f"{Path(r.path).name}: " + " ".join(r.symbols) for r in results]}
    truth = rec["truth"]
    if truth is not None:
        wrong = [i for i, (s, t) in enumerate(zip(strings, truth)) if s != t]
        data["matches_truth"] = not wrong
        if wrong:
            raise StageFailed("vision misread demonstration " + ", ".join(
                f"{i + 1} (read {' '.join(strings[i]) or 'nothing'}, shown {' '.join(truth[i])})" for i in wrong),
                data["_details"], data)
    if any(not s for s in strings):
        raise StageFailed("a recording gave no connection symbol", data["_details"], data)
    return data


def stage_learning(ctx: DemoContext) -> dict:
    strings = ctx.results["vision"]["strings"]
    stages = seed_stages(strings, "brzozowski")
    dfa = stages.minimal
    fig8 = sorted(map(tuple, strings)) == sorted(read_demonstrations(ctx.options.grammar(*DEMONSTRATIONS)))
    source = "the demo's recordings"
    learned_mg = ctx.out / "assembly" / "learned.mg"
    atomic_write(learned_mg, mg_document("demonstrated", dfa, source, "brzozowski", "auto", strings=strings))
    document = {"regex": format_regex(stages.regex), "nfa": {"states": stages.nfa.n_states,
                                                              "transitions": stages.nfa.n_transitions},
                "subset": {"states": stages.subset.n_states, "transitions": stages.subset.n_transitions},
                "dfa": dfa.to_json()}
    target = ctx.write_json("assembly/dfa.json", document)
    svg = dfa_svg(dfa, "demonstrated")
    atomic_write(ctx.out / "assembly" / "dfa.svg", svg)
    data = {"demonstrations": len(strings), "alphabet": len(dfa.alphabet), "regex": document["regex"],
            "nfa": document["nfa"], "subset": document["subset"],
            "dfa": {"states": dfa.n_states, "transitions": dfa.n_transitions, "accepting": len(dfa.accepting)},
            "fig8": fig8, "expected": {"states": FIG8_DFA[0], "transitions": FIG8_DFA[1]} if fig8 else None,
            "files": {"learned": str(learned_mg), "dfa": target, "svg": str(ctx.out / "assembly" / "dfa.svg")},
            "_dfa": dfa, "_svg": svg, "_edges": list(dfa.edges()),
            "_details": [f"regex: {document['regex']}",
                         f"NFA {stages.nfa.n_states} states; subset DFA {stages.subset.n_states} states; "
                         f"minimum DFA {dfa.n_states} states, {dfa.n_transitions} transitions"]}
    if fig8 and (dfa.n_states, dfa.n_transitions) != FIG8_DFA:
        raise StageFailed(f"Fig. 8's demonstrations gave a DFA of {dfa.n_states} states and {dfa.n_transitions} "
                          f"transitions, not {FIG8_DFA[0]} and {FIG8_DFA[1]} (Fig. 11)", data["_details"], data)
    return data


def _report_row(name: str, report) -> dict:
    return {"file": report.source, "ok": report.ok, "summary": report.summary(),
            "results": [{"rule": r.rule, "subject": r.subject, "origin": r.origin, "status": r.status.value,
                         "verdict": report.verdict(r), "message": r.message} for r in report.ordered()]}


def stage_verification(ctx: DemoContext) -> dict:
    learned_path = ctx.results["learning"]["files"]["learned"]
    assembly_path = ctx.options.grammar(GRAMMAR)
    bar = ctx.progress.bar("verifying")
    reports = {}
    for i, (name, path) in enumerate((("learned", learned_path), ("assembly", assembly_path))):
        bar(i, 2, Path(path).name)
        reports[name] = verify.run(load(path), shipped.verify_options())
    bar(2, 2, "done")
    files = {}
    for name, report in reports.items():
        files[f"{name}_json"] = ctx.write_json(f"assembly/verify-{name}.json", report.to_json())
        atomic_write(ctx.out / "assembly" / f"verify-{name}.html", verify.render(report, "html"))
        files[f"{name}_html"] = str(ctx.out / "assembly" / f"verify-{name}.html")
    # the learned language against the automaton the paper prints (Fig. 8 in assembly.mg)
    assembly = load(assembly_path)
    same, witness = (None, None)
    if ctx.results["learning"]["fig8"] and "fig8" in assembly.automaton_map:
        same, witness = equivalent(ctx.results["learning"]["_dfa"],
                                   automaton_dfa(assembly.automaton_map["fig8"], Path(assembly_path).parent))
    rows = {name: _report_row(name, r) for name, r in reports.items()}
    data = {"reports": {n: {"file": r["file"], "ok": r["ok"], "summary": r["summary"]} for n, r in rows.items()},
            "learned_equals_fig8": same, "files": files, "_rows": rows,
            "_details": [f"{r.rule} {r.subject}: {r.status.value} {r.message}"
                         for rep in reports.values() for r in rep.results]}
    problems = [f"{Path(r.source).name}: {r.summary()['fail']} failed, {r.summary()['error']} undecided"
                for r in reports.values() if not r.ok]
    if same is False:
        problems.append(f"the learned automaton differs from Fig. 8's on {' '.join(witness) or 'the empty word'}")
    if problems:
        raise StageFailed("; ".join(problems), data["_details"], data)
    return data


def stage_reenactment(ctx: DemoContext) -> dict:
    learned_path = ctx.results["learning"]["files"]["learned"]
    with ctx.progress.clock("reenacting the assembly"):
        result = simulate(learned_path, out=ctx.out / "assembly" / "reenactment")
    s = result.summary()
    data = {"string": s["string"], "simulation": s["status"], "completed": s["completed"],
            "graph_matches": s["graph_matches"], "collisions": len(s["collisions"]),
            "placements_checked": s["placements_checked"], "paths_checked": s["paths_checked"],
            "sim_time": s["sim_time"], "ticks": s["ticks"],
            "max_position_error_mm": max((c["position_error_mm"] for c in s["connections"]), default=0.0),
            "max_angle_error_deg": max((c["angle_error_deg"] for c in s["connections"]), default=0.0),
            "files": dict(s["files"]), "_summary": s,
            "_details": [f"{c['symbol']}: {c['position_error_mm']:.2f} mm, {c['angle_error_deg']:.2f}° "
                         f"{'ok' if c['ok'] else 'OUT OF TOLERANCE'}" for c in s["connections"]]}
    problems = []
    if s["fault"]:
        problems.append(f"{s['status']}: {s['fault']['message']}")
    if s["collisions"]:
        problems.append("collisions: " + "; ".join(", ".join(c["objects"]) for c in s["collisions"]))
    if not s["graph_matches"]:
        problems.append("the final connection graph differs from the demonstrated one")
    if not result.completed and not problems:
        problems.append("a connection is out of tolerance (2 mm, 2°)")
    if problems:
        raise StageFailed("; ".join(problems), data["_details"], data)
    return data
