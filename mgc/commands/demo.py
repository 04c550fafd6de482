"""``mgc demo``: both seed scenarios end to end on the shipped defaults, with a report (`mgc.demo`).

Text: one line per stage as it finishes (with ``--verbose`` its details: the derivation, the recognizer's
reports, the learned regex, every verified property…), then a summary and where the report is. Progress
bars go to stderr on a terminal (never with ``--format json``). ``--format json`` prints the summary
(docs/cli.md, `mgc demo`). Exit 0 when every stage succeeded, 1 when one failed (its message names the
stage and why; the stages that need it are skipped), 2 for usage errors.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mgc.commands._args import output_path, positive_int
from mgc.demo import DEFAULT_FRAMES, DEFAULT_OUT, DemoOptions, StageOutcome, run_demo
from mgc.progress import Progress
from mgc.output import emit_json

MARK = {"ok": "ok     ", "failed": "FAILED ", "skipped": "skipped"}



def register(subparsers) -> None:
    p = subparsers.add_parser("demo", help="run both seed scenarios end to end, with a report",
                              description="Teleoperation (a command parsed, planned, executed on the simulated "
                                          "arm and recognized) and assembly (RGBD demonstrations → vision → "
                                          "minimum DFA → verification → reenactment) on the shipped grammars; "
                                          "writes an HTML report with its JSON and PNG files.")
    p.add_argument("--out", type=output_path, default=DEFAULT_OUT, metavar="DIR", help=f"report folder (default {DEFAULT_OUT}/)")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.add_argument("--verbose", action="store_true", help="print every stage's details, and why a stage failed")
    p.add_argument("--frames", type=positive_int, default=DEFAULT_FRAMES, metavar="N",
                   help=f"video frames per phase of each demonstrated move (default {DEFAULT_FRAMES})")
    p.add_argument("--grammars", metavar="DIR", help="the grammars folder (default: the shipped grammars/)")
    p.add_argument("--recording", action="append", default=[], metavar="REC.npz",
                   help="use this RGBD recording instead of synthesizing Fig. 8's (repeatable)")
    p.add_argument("--jobs", type=positive_int, metavar="N", help="processes for vision (default: one per core)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    grammars_dir = Path(args.grammars) if args.grammars else None
    if grammars_dir is not None and not grammars_dir.is_dir():
        print(f"mgc demo: --grammars {args.grammars}: not a folder", file=sys.stderr)
        return 2
    options = DemoOptions(out=Path(args.out), grammars_dir=grammars_dir, frames=args.frames,
                          recordings=tuple(Path(r) for r in args.recording), jobs=args.jobs, verbose=args.verbose)
    text = args.format == "text"
    progress = Progress(sys.stderr, enabled=None if text else False)

    def on_stage(outcome: StageOutcome) -> None:
        if text:
            show_stage(outcome, args.verbose)

    if text:
        print(f"mgc demo: writing the report to {options.out}/", flush=True)
    result = run_demo(options, progress, on_stage)
    if text:
        sys.stdout.write(format_summary(result.summary()))
    else:
        emit_json(result.summary())
    return result.exit_code


def show_stage(outcome: StageOutcome, verbose: bool) -> None:
    """One line for the stage; its details with --verbose (a failure's details go to stderr)."""
    line = f"[{MARK[outcome.status]}] {outcome.part:<13} {outcome.name:<12} {outcome.seconds:6.1f} s  "
    line += outcome.message if outcome.status != "ok" else headline(outcome.name, outcome.data)
    print(line, flush=True)
    if outcome.status == "ok" and outcome.name == "execution" and not verbose:
        for t in outcome.data["_timeline"]:  # the recognizer's running report is the point of the stage
            print(f"      after {t['action']}: {' '.join(t['sentences'])}")
    if verbose:
        stream = sys.stderr if outcome.status == "failed" else sys.stdout
        for d in outcome.details or outcome.data.get("_details", ()):
            stream.write(f"      {d}\n")
        stream.flush()


def headline(name: str, d: dict) -> str:
    """The key numbers of a stage that succeeded, in one line."""
    if name == "grammars":
        return f"{d['files']} grammars check clean and compile"
    if name == "command":
        return f"{d['readings']} reading: {d['logical_form']}"
    if name == "plan":
        return f"{d['length']} actions, verified: {' '.join(d['actions'])}"
    if name == "execution":
        last = " ".join(d["final_report"])
        return (f"{d['executed']} actions in {d['duration']:.2f} s, collisions {d['collisions']}; "
                f"recognized {', '.join(d['recognized'])}: \"{last}\"")
    if name == "recordings":
        if not d["synthesized"]:
            return f"{len(d['paths'])} recordings given"
        return f"{len(d['paths'])} recordings, {sum(d['frames'])} frames"
    if name == "vision":
        return f"{len(d['strings'])} strings from {d['frames']} frames ({d['fps']} frames/s)" + (
            ", equal to the demonstrations" if d.get("matches_truth") else "")
    if name == "learning":
        return (f"NFA {d['nfa']['states']} states → minimum DFA {d['dfa']['states']} states, "
                f"{d['dfa']['transitions']} transitions")
    if name == "verification":
        parts = [f"{Path(r['file']).name} {r['summary']['pass']} pass, {r['summary']['fail']} fail"
                 for r in d["reports"].values()]
        if d.get("learned_equals_fig8"):
            parts.append("learned = Fig. 8")
        return "; ".join(parts)
    if name == "reenactment":
        return (f"{d['simulation']}, graph matches: {'yes' if d['graph_matches'] else 'no'}, collisions "
                f"{d['collisions']}, {d['placements_checked']} placements checked, {d['sim_time']:.1f} s simulated")
    return ""


def format_summary(summary: dict) -> str:
    counts = {s: sum(x["status"] == s for x in summary["stages"]) for s in ("ok", "failed", "skipped")}
    lines = ["", f"mgc demo: {'all ' if summary['ok'] else ''}{counts['ok']} of {len(summary['stages'])} stages ok"
             + (f", {counts['failed']} failed, {counts['skipped']} skipped" if not summary["ok"] else "")
             + f" in {summary['seconds']:.1f} s"]
    for s in summary["stages"]:
        if s["status"] == "failed":
            lines.append(f"  {s['message']}")
    lines.append(f"report: {summary['files']['report']} (data: {summary['files']['summary']})")
    lines.append("live: mgc teleop grammars/pick_up.mg — the teleoperation stage as a conversation, command by "
                 "command, in a browser or with --repl (docs/teleop.md)")
    return "\n".join(lines) + "\n"
