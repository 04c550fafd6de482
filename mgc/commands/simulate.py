"""``mgc simulate TASK.mg``: the arm reenacts the assembly through the pick-and-place Motion Grammar.

Prints a summary (text, or ``--format json``: the shape documented in docs/cli.md, with ``graph_matches``
and ``collisions``); ``--trace`` prints the online parser's trace (tick, production, token, rule). Exit 0 when
every connection was made at its planned place and the final graph equals the demonstrated one, 1 otherwise
(a fault, a refused placement or path) or on bad input.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mgc.output import emit_json
from mgc.simulate import SimulateSettings, SimulationResult, simulate
from mgc.commands._args import output_path


def register(subparsers) -> None:
    p = subparsers.add_parser("simulate", help="reenact a learned assembly with the simulated arm",
                              description="Pick a string of the file's assembly automaton (or --string), expand "
                                          "each connection symbol through the pick-and-place grammar (Fig. 13) "
                                          "and the trapezoid profiles (Fig. 12), and run the 7-DOF arm with "
                                          "collision checks, parsing the sensor stream online.")
    p.add_argument("file", metavar="TASK.mg")
    p.add_argument("--string", metavar="SYMBOLS", help='the assembly string, e.g. "1.0-0→0.0-0 1.0-0→0.1-0" '
                                                       "(default: the automaton's first word)")
    p.add_argument("--automaton", metavar="NAME", help="the assembly automaton (default: the file's first)")
    p.add_argument("--grammar", metavar="NAME", help="the pick-and-place grammar (default: pick_place of the "
                                                     "file, else the shipped grammars/assembly.mg)")
    p.add_argument("--supervisor", metavar="NAME", help="an automaton of the file that supervises the symbols")
    p.add_argument("--rate", type=float, default=SimulateSettings.rate, help="control rate in Hz (default 100)")
    p.add_argument("--out", type=output_path, metavar="DIR", help="write summary.json, trajectory.json, trace.json, assembly.png and replay.html (3D)")
    p.add_argument("--trace", action="store_true", help="print the online parser's trace")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.add_argument("--no-progress", action="store_true",
                   help="no elapsed-time clock on stderr (there is none with --format json or off a terminal)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if not args.rate > 0:
        print("mgc simulate: --rate must be positive", file=sys.stderr)
        return 2
    from mgc.progress import command_progress

    progress = command_progress(args.format, args.no_progress)
    with progress.clock(f"reenacting {Path(args.file).name} at {args.rate:g} Hz"):
        result = simulate(args.file, args.string, automaton=args.automaton, grammar=args.grammar,
                          supervisor=args.supervisor, settings=SimulateSettings(rate=args.rate), out=args.out)
    if args.trace and args.format == "text":
        for entry in result.trace:
            print(entry)
    if args.format == "json":
        summary = result.summary()
        if args.trace:
            summary["trace"] = [e.to_json() for e in result.trace]
        emit_json(summary)
    else:
        sys.stdout.write(format_summary(result))
    return 0 if result.completed else 1


def format_summary(result: SimulationResult) -> str:
    lines = [f"automaton {result.automaton}: " + " ".join(result.string)]
    for c in result.connections:
        lines.append(f"  {c['symbol']}: {c['position_error_mm']:.2f} mm, {c['angle_error_deg']:.2f}°  "
                     + ("ok" if c["ok"] else "OUT OF TOLERANCE"))
    lines.append("graph matches the demonstration: " + ("yes" if result.graph_matches else "no"))
    lines.append("collisions: " + ("; ".join(f"{c['kind']}: {', '.join(c['objects'])}" for c in result.collisions)
                                   or "none"))
    if result.fault:
        f = result.fault
        lines.append(f"fault ({f['kind']}) at t = {f['time']:.2f} s: {f['message']}")
        if f.get("stack"):
            lines.append("  parse stack (top first): " + " ".join(f["stack"]))
        lines.append("  the arm was stopped (zero joint velocity)")
    lines.append(f"{result.status} after {result.sim_time:.2f} s simulated ({result.ticks} ticks, "
                 f"{result.wall_time:.1f} s wall), {result.paths_checked} paths and "
                 f"{result.placements_checked} placements checked")
    if result.files:
        lines.append("files: " + ", ".join(f"{k} {v}" for k, v in result.files.items()))
    return "\n".join(lines) + "\n"
