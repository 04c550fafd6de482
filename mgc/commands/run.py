"""``mgc run FILE.mg "COMMAND"``: translate → plan → execute on the simulated arm → recognize (`mgc.run`).

Prints a summary (text, or ``--format json``: the documented shape in docs/cli.md, with a ``collisions``
list that is empty when none occurred). A progress bar goes to stderr. Exit 0 when every planned action was
executed successfully, 1 when the run stopped early (a failed action, a collision, a joint-limit
violation) or on any error (bad file, command, plan, scene).
"""
from __future__ import annotations

import argparse
import sys

from mgc.progress import command_progress
from mgc.output import emit_json
from mgc.run import RunResult, run_pipeline
from mgc.commands._args import output_path, positive_int


def register(subparsers) -> None:
    p = subparsers.add_parser("run", help="plan a command and execute it on the simulated arm",
                              description="Translate an operator command, plan it, execute the plan on the "
                                          "simulated 7-DOF arm with collision checking, then recognize the "
                                          "executed actions; writes a trajectory log and plot with --out.")
    p.add_argument("file", metavar="FILE.mg")
    p.add_argument("text", nargs="?", metavar="COMMAND", help="the operator's command")
    p.add_argument("--task", action="append", default=[], metavar="TASK",
                   help="plan these tasks (in order) instead of a command, e.g. 'pick_up(block1)'")
    p.add_argument("--reading", type=positive_int, metavar="N", help="choose reading N when the command is ambiguous")
    p.add_argument("--scene", metavar="SCENE.json", help="object positions (default: scenes/<name>.json "
                                                          "next to the file, then the shipped one)")
    p.add_argument("--out", type=output_path, metavar="DIR", help="write trajectory.json, trajectory.png, summary.json and replay.html (3D) here")
    p.add_argument("--package-dir", action="append", default=[], metavar="DIR",
                   help="where package:// and $(find PKG) of the robot's URDF or xacro are looked for "
                        "(repeatable; then ROS_PACKAGE_PATH, then the folders above the file)")
    p.add_argument("--fail-at", metavar="ACTION", help="make this action (NAME or NAME(args)) fail in simulation")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    progress = command_progress(args.format, args.no_progress, sys.stderr).bar("executing")
    result = run_pipeline(args.file, args.text, args.task, scene_path=args.scene, out=args.out,
                          fail_at=args.fail_at, reading=args.reading, progress=progress,
                          package_dirs=args.package_dir)
    for note in result.warnings:
        sys.stderr.write(f"{result.scene.robot}: warning: {note}\n")
    if args.format == "json":
        emit_json(result.summary())
    else:
        sys.stdout.write(format_summary(result))
    return 0 if result.completed else 1


def format_summary(result: RunResult) -> str:
    ex = result.execution
    lines = ["plan: " + " ".join(str(a) for a in result.plan.actions), "executed:"]
    for a in ex.actions:
        note = f"  {a.message}" if a.message else ""
        lines.append(f"  {a.start:6.2f}-{a.end:6.2f} s  {a}  {a.outcome}{note}")
    skipped = result.plan.actions[len(ex.actions):]
    if skipped:
        lines.append("not executed: " + " ".join(str(a) for a in skipped))
    lines.append("collisions: " + ("; ".join(str(v) for v in ex.violations if v.kind == "collision") or "none"))
    limits = [str(v) for v in ex.violations if v.kind == "joint_limit"]
    if limits:
        lines.append("joint limits: " + "; ".join(limits))
    if result.reports:
        last = result.reports[-1]
        done = [c.task for c in last.completed if c.goal]
        lines.append("recognized: " + (", ".join(done) if done else "no goal completed"))
        lines.extend(str(p) for p in last.pending)
        for s in last.sentences:
            lines.append(s)
    lines.append(("completed" if result.completed else "stopped") + f" after {ex.times[-1]:.2f} s")
    if result.files:
        lines.append(f"trajectory: {result.files['trajectory']}, plot: {result.files['plot']}, "
                     f"replay: {result.files['replay']}")
    return "\n".join(lines) + "\n"
