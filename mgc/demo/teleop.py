"""Stage 1 of `mgc demo`: teleoperation (seed 000) on ``grammars/pick_up.mg``.

``command``: the operator's sentence → CCG derivation and λ-term → task network (`dsl.ccg.parse_command`);
``plan``: the network → HTN plan, accepted by the independent checker (`dsl.htn.plan`);
``execution``: the plan on the simulated LWA3 with collision checks, and the recognizer's report after every
executed primitive in controlled language (`mgc.run.run_pipeline`).
"""
from __future__ import annotations

from dsl import load
from dsl.ccg import derivation_to_json, format_derivation, parse_command
from dsl.htn import plan
from dsl.core import format_term

from mgc.demo.context import DemoContext, StageFailed
from mgc.run import run_pipeline

COMMAND = "robot pick up the wooden block from the ground"
"""The seed's example command (Section IV)."""

GRAMMAR = "pick_up.mg"
GOAL = "PickUp(block1)"
"""The goal the recognizer must report completed once the plan has run."""


def stage_command(ctx: DemoContext) -> dict:
    path = ctx.options.grammar(GRAMMAR)
    domain = load(path)
    parsed = parse_command(domain, COMMAND)
    if not parsed.ok or parsed.network is None:
        raise StageFailed(f"{COMMAND!r} does not translate into one task network",
                          [str(d.message) for d in parsed.errors])
    reading = parsed.readings[parsed.selected]
    derivation_text = format_derivation(reading.derivation, parsed.tokens)
    document = {"command": COMMAND, "file": str(path), "tokens": [t.text for t in parsed.tokens],
                "readings": len(parsed.readings), "logical_form": format_term(reading.lf),
                "derivation": derivation_to_json(reading.derivation, parsed.tokens),
                "derivation_text": derivation_text, "task_network": parsed.network.to_json()}
    target = ctx.write_json("teleoperation/derivation.json", document)
    return {"command": COMMAND, "file": str(path), "readings": len(parsed.readings),
            "logical_form": document["logical_form"], "tokens": document["tokens"],
            "task_network": document["task_network"], "files": {"derivation": target},
            "_document": document, "_domain": domain, "_network": parsed.network,
            "_details": ["derivation:", *derivation_text.splitlines()]}


def stage_plan(ctx: DemoContext) -> dict:
    command = ctx.results["command"]
    found = plan(command["_domain"], command["_network"])
    if not found.verified:
        raise StageFailed("the plan was not accepted by the plan checker")
    document = found.to_json()
    target = ctx.write_json("teleoperation/plan.json", document)
    return {"actions": [str(a) for a in found.actions], "length": len(found.actions), "verified": found.verified,
            "search_nodes": found.nodes, "files": {"plan": target}, "_plan": found, "_document": document}


def stage_execution(ctx: DemoContext) -> dict:
    planned = ctx.results["plan"]["actions"]
    bar = ctx.progress.bar("executing on the arm")
    result = run_pipeline(ctx.options.grammar(GRAMMAR), COMMAND, out=ctx.out / "teleoperation", progress=bar)
    summary = result.summary()
    executed = [f"{a['action']}({', '.join(a['args'])})" for a in summary["executed"]]
    timeline = [{"action": a, "outcome": e["outcome"], "start": e["start"], "end": e["end"],
                 "message": e["message"], "sentences": r["sentences"],
                 "completed": [c["task"] for c in r["completed"]],
                 "pending": [p["goal"] for p in r["pending"]]}
                for a, e, r in zip(executed, summary["executed"], summary["recognition"])]
    recognized = [c["task"] for c in summary["goals"]["completed"]]
    data = {"executed": len(executed), "planned": len(planned), "completed": result.completed,
            "duration": round(summary["duration"], 3), "collisions": len(summary["collisions"]),
            "violations": len(summary["violations"]), "recognized": recognized,
            "final_report": summary["recognition"][-1]["sentences"] if summary["recognition"] else [],
            "files": dict(summary["files"]), "_summary": summary, "_timeline": timeline,
            "_details": [f"{t['action']}: {t['outcome']} | {' '.join(t['sentences'])}" for t in timeline]}
    ctx.write_json("teleoperation/recognition.json", timeline)
    data["files"]["recognition"] = str(ctx.out / "teleoperation" / "recognition.json")
    problems = []
    if executed != planned:
        problems.append(f"executed {executed}, planned {planned}")
    if not result.completed:
        problems.append("the run stopped before the end of the plan")
    if summary["collisions"] or summary["violations"]:
        problems.append("; ".join(f"{v['kind']} at {v['time']:.2f} s: {', '.join(v['links'] or v['joints'])}"
                                  for v in summary["violations"]))
    if GOAL not in recognized:
        problems.append(f"the recognizer did not report {GOAL} completed (it reports {recognized or 'none'})")
    if problems:
        raise StageFailed("; ".join(problems), data["_details"], data)
    return data
