"""Plan recognition on real domains: IPC 2020 HTN problems, planner-produced plans observed one action at a time.

For every domain of the IPC 2020 HTN tracks (``../shared/ipc2020`` on the development machines; never copied
into the project, never needed by the tests) and its first problems: read the HDDL (`dsl.hddl`), plan with
our planner (`dsl.htn.plan`, in a child process, with a CPU limit), derive the recognition lexicon
from the domain's methods (`dsl.recognize.derive`), and observe the plan's actions one by one
(`Recognizer.observe` and the full report) for at most `--recognize-cpu` CPU seconds. Reported per problem:
how many of the plan's actions were observed within that budget, the CPU time per observation (mean, p99),
whether and where the beam cut, rejected observations, and the rank of each task of the problem's initial
network among the goals by probability (its probability of being completed or pending; 1 = most probable)
after 25/50/75/100% of the plan (a checkpoint the budget did not reach is left out). A task whose decomposition in
the plan has no action (Multiarm-Blocksworld's second arm, done by an empty method) is *silent*: nothing observed
belongs to it, so under the exact semantics no explanation starts it; its rank is shown as ``s`` and left out of
"ranked first" (the count of silent tasks is printed; plans saved by an older run carry no tree, and all their
tasks count). A domain that does not
import, a problem our planner does not solve within the limits, and a domain whose orders the derived lexicon
cannot express (W861 orders that are not series-parallel, W862 recursion it cannot express, W863 more
optional subtasks than `MAX_OPTIONAL`) are reported with the reason and skipped.

    python benchmarks/bench_recognize_ipc.py [ROOT] [--problems N] [--plan-cpu S] [--recognize-cpu S] [--json OUT]
                                             [--only DOMAIN,…] [--plans FOLDER]

Re-run it as the HDDL reader and the planner improve: nothing here depends on which domains work today.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

def _default_root() -> Path:
    """``shared/ipc2020`` beside the checkout or beside any folder above it (worktrees sit deeper)."""
    here = Path(__file__).resolve().parents[1]
    for folder in here.parents:
        if (folder / "shared" / "ipc2020").is_dir():
            return folder / "shared" / "ipc2020"
    return here.parent / "shared" / "ipc2020"


DEFAULT_ROOT = _default_root()
FRACTIONS = (0.25, 0.5, 0.75, 1.0)


def problems(folder: Path) -> list[tuple[Path, Path]]:
    """(domain file, problem file) pairs of one IPC domain folder, in name order: ``X-domain.hddl`` beside
    ``X.hddl``, else the folder's ``domain.hddl``."""
    out = []
    shared = folder / "domain.hddl"
    for p in sorted(folder.glob("*.hddl")):
        if p.name == "domain.hddl" or p.stem.endswith("-domain"):
            continue
        own = p.with_name(p.stem + "-domain.hddl")
        d = own if own.exists() else shared
        if d.exists():
            out.append((d, p))
    return out


# ------------------------------------------------------------------------------------------------ one problem


def one(domain_file: str, problem_file: str, max_nodes: int, beam: int, plan_cpu: float,
        recognize_cpu: float, plans: str = "") -> dict:
    """Everything measured on one problem (run in a child process). Times are CPU times (the machine is
    shared); recognition stops after `recognize_cpu` CPU seconds, and the result says how far it got. With
    `plans` (a folder), the plan is read from there when an earlier run saved it, and saved otherwise."""
    from dsl.core import LimitExceeded, MgError, atomic_write
    from dsl.hddl import GOAL_ACTION, read_hddl
    from dsl.htn import plan
    from dsl.recognize import Recognizer, derive

    try:
        imported = read_hddl(domain_file, problem_file)
    except MgError as e:
        return {"skipped": "import", "reason": str(e).splitlines()[0][:200]}
    domain = imported.domain
    if domain.network is None:
        return {"skipped": "import", "reason": "the problem has no initial task network"}
    saved = _saved_plan(plans, domain_file, problem_file)
    t0 = time.process_time()
    if saved is not None and saved.exists():
        known = json.loads(saved.read_text(encoding="utf-8"))
        if "skipped" in known:
            return known
        actions, silent = known["actions"], set(known.get("silent", ()))
    else:
        try:
            found = plan(domain, domain.network, max_nodes=max_nodes, timeout=plan_cpu)
        except (LimitExceeded, MgError) as e:
            skipped = {"skipped": "plan", "reason": str(e).splitlines()[0][:200]}
            if saved is not None:
                atomic_write(saved, json.dumps(skipped))
            return skipped
        actions = [str(a) for a in found.actions if a.name != GOAL_ACTION]
        silent = {str(root.task) for root in found.tree
                  if not any(leaf.task.name != GOAL_ACTION for leaf in root.leaves())}
        if saved is not None:
            atomic_write(saved, json.dumps({"actions": actions, "silent": sorted(silent)}))
    planning = time.process_time() - t0
    derivation = derive(domain)
    unexpressed = sorted({d.code for d in derivation.diagnostics if d.code in ("W861", "W862", "W863")})
    if unexpressed:
        return {"skipped": "lexicon", "reason": "orders the derived lexicon cannot express: "
                + ", ".join(unexpressed), "plan_length": len(actions)}
    rec = Recognizer(domain, derivation.recognition, beam=beam)
    tasks = [str(t) for t in domain.network.alpha.values() if t.name in domain.task_map]
    checkpoints = {max(1, math.ceil(f * len(actions))): f for f in FRACTIONS}
    state = rec.initial()
    times, ranks, rejected, cut_at = [], {}, 0, None
    spent = 0.0
    for i, text in enumerate(actions):
        if spent > recognize_cpu:
            break
        obs = rec.parse(text, i)
        t = time.process_time()
        state = rec.observe(state, obs)
        report = rec.report(state)
        times.append(time.process_time() - t)
        spent += times[-1]
        rejected += report.rejected
        if report.approximate and cut_at is None:
            cut_at = i + 1
        if i + 1 in checkpoints:
            ranks[str(checkpoints[i + 1])] = ["s" if task in silent else rank(report, task) for task in tasks]
    ms = sorted(x * 1e3 for x in times)
    return {"plan_length": len(actions), "observed": len(times), "planning_s": round(planning, 2), "tasks": tasks,
            "entries": len(rec.lexicon.entries), "components": rec.factored,
            "mean_ms": statistics.fmean(ms) if ms else 0.0, "p99_ms": ms[int(len(ms) * 0.99)] if ms else 0.0,
            "beam_cut_at": cut_at, "rejected": rejected, "ranks": ranks}


def _saved_plan(plans: str, domain_file: str, problem_file: str) -> Path | None:
    """Where the plan of this problem is kept in the folder `plans` (None: no folder given)."""
    if not plans:
        return None
    folder = Path(plans)
    folder.mkdir(parents=True, exist_ok=True)
    d, p = Path(domain_file), Path(problem_file)
    return folder / f"{d.parent.parent.name}--{d.parent.name}--{p.stem}.json"


def _matches(goal: str, task: str) -> bool:
    """The reported goal names the task, parameters not known yet (``?x``) standing for any object."""
    g_name, _, g_args = goal.partition("(")
    t_name, _, t_args = task.partition("(")
    ga, ta = g_args.rstrip(")").split(", "), t_args.rstrip(")").split(", ")
    return g_name == t_name and len(ga) == len(ta) and all(a == b or a.startswith("?") for a, b in zip(ga, ta))


def rank(report, task: str) -> int | None:
    """1 + the number of goals more probable (completed or pending) than `task` — scored by the most probable
    reported goal that names it, unknown parameters allowed; None when none does."""
    score: dict[str, float] = {}
    for c in report.completed:
        if c.goal:
            score[c.task] = max(score.get(c.task, 0.0), c.probability)
    for p in report.pending:
        score[p.goal] = max(score.get(p.goal, 0.0), p.probability)
    mine = [g for g in score if _matches(g, task)]
    if not mine:
        return None
    best = max(score[g] for g in mine)
    return 1 + sum(1 for g, s in score.items() if g not in mine and s > best + 1e-12)


# ------------------------------------------------------------------------------------------------ driver


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root", nargs="?", default=str(DEFAULT_ROOT), help=f"IPC 2020 folder (default {DEFAULT_ROOT})")
    ap.add_argument("--problems", type=int, default=2, help="first problems per domain (default 2)")
    ap.add_argument("--plan-seconds", type=float, default=600.0,
                    help="wall-clock limit per problem, planning and recognition (default 600)")
    ap.add_argument("--max-nodes", type=int, default=1_000_000, help="planner node budget (default 1,000,000)")
    ap.add_argument("--plan-cpu", type=float, default=30.0, help="planner CPU seconds (default 30)")
    ap.add_argument("--recognize-cpu", type=float, default=30.0,
                    help="CPU seconds of recognition per problem; the rest of the plan is not observed (default 30)")
    ap.add_argument("--beam", type=int, default=256)
    ap.add_argument("--only", default="", help="comma-separated domain names (default: all)")
    ap.add_argument("--json", default="", help="write every result to this file")
    ap.add_argument("--plans", default="", help="folder of saved plans: read a problem's plan from it when an "
                    "earlier run saved one there, else plan and save it (for repeated runs of the recognition)")
    ap.add_argument("--one", nargs=2, metavar=("DOMAIN", "PROBLEM"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:
        print(json.dumps(one(args.one[0], args.one[1], args.max_nodes, args.beam, args.plan_cpu,
                             args.recognize_cpu, args.plans)))
        return 0
    root = Path(args.root)
    if not root.is_dir():
        print(f"{root}: no IPC 2020 folder here (give its path)", file=sys.stderr)
        return 1
    only = {n for n in args.only.split(",") if n}
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}; "
          f"plan limit {args.plan_cpu:.0f} CPU s / {args.plan_seconds:.0f} s wall / {args.max_nodes} nodes, "
          f"beam {args.beam}, recognition {args.recognize_cpu:.0f} CPU s per problem; times are CPU ms")
    print(f"{'track/domain':<40} {'problem':<28} {'obs/len':>9} {'mean ms':>8} {'p99 ms':>8} {'cut':>5} {'rej':>4}"
          f"  ranks of the true tasks at 25/50/75/100%")
    results = []
    for track in sorted(p for p in root.iterdir() if p.is_dir()):
        for folder in sorted(p for p in track.iterdir() if p.is_dir()):
            if only and folder.name not in only:
                continue
            for d, p in problems(folder)[: args.problems]:
                cmd = [sys.executable, __file__, "--one", str(d), str(p), "--max-nodes", str(args.max_nodes),
                       "--beam", str(args.beam), "--plan-cpu", str(args.plan_cpu),
                       "--recognize-cpu", str(args.recognize_cpu), "--plans", args.plans]
                try:
                    done = subprocess.run(cmd, capture_output=True, text=True, timeout=args.plan_seconds)
                    r = json.loads(done.stdout.strip().splitlines()[-1]) if done.stdout.strip() else \
                        {"skipped": "error", "reason": (done.stderr.strip().splitlines() or ["no output"])[-1][:200]}
                except subprocess.TimeoutExpired:
                    r = {"skipped": "plan", "reason": f"no result within {args.plan_seconds:.0f} s"}
                r.update(track=track.name, domain=folder.name, problem=p.name)
                results.append(r)
                name = f"{track.name}/{folder.name}"
                if "skipped" in r:
                    print(f"{name:<40} {p.name[:28]:<28} skipped ({r['skipped']}): {r['reason']}", flush=True)
                    continue
                ranks = " | ".join(",".join("-" if x is None else str(x) for x in r["ranks"].get(str(f), []))
                                   for f in FRACTIONS)
                seen = f"{r['observed']}/{r['plan_length']}"
                print(f"{name:<40} {p.name[:28]:<28} {seen:>9} {r['mean_ms']:8.3f} {r['p99_ms']:8.3f}"
                      f" {r['beam_cut_at'] or '-':>5} {r['rejected']:>4}  {ranks}", flush=True)
    ran = [r for r in results if "skipped" not in r]
    print(f"\n{len(ran)} of {len(results)} problems recognized; skipped: " + ", ".join(
        f"{k} {sum(1 for r in results if r.get('skipped') == k)}" for k in ("import", "plan", "lexicon", "error")))
    if ran:
        short = [r for r in ran if r["plan_length"] <= 200]
        whole = [r for r in ran if r["observed"] == r["plan_length"]]
        first = [r for r in whole if all(x in (1, "s") for x in r["ranks"].get("1.0", [None]))
                 and any(x == 1 for x in r["ranks"].get("1.0", []))]
        silent = sum(r["ranks"].get("1.0", []).count("s") for r in whole)
        fast = [r for r in short if r["mean_ms"] <= 1.0]
        print(f"whole plan observed within the recognition budget in {len(whole)} of {len(ran)}")
        print(f"per-problem mean CPU ms per observation: median {statistics.median(r['mean_ms'] for r in ran):.3f}, "
              f"mean {statistics.fmean(r['mean_ms'] for r in ran):.3f}; plans of <= 200 actions: {len(short)}, "
              f"<= 1 ms in {len(fast)}, worst mean {max((r['mean_ms'] for r in short), default=0):.3f} ms; "
              f"beam cut in {sum(1 for r in ran if r['beam_cut_at'])}")
        print(f"true tasks all first after the whole plan in {len(first)} of the {len(whole)} runs that observed "
              f"it ({100 * len(first) / max(1, len(whole)):.0f}%); silent tasks (no action in the plan) left out: "
              f"{silent}")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
