"""`mgc plan` on the IPC 2020 HTN benchmarks as an HDDL user runs it: the first problems of every domain, each
checked by the competition's own verifier.

Usage: ``.venv/bin/python benchmarks/bench_ipc.py DIR [--verifier PATH] [--per-domain 3] [--timeout 30]
[--jobs 2] [--cluster ADDRESS] [--results FOLDER] [--max-memory 4096] [--only NAME] [--out results.json]``.

DIR holds domain folders (``DIR/total-order/Transport/…`` or ``DIR/Transport/…``; on the development machines
``../shared/ipc2020/``, never copied into the project). The problems and their domains are found as
``mgc plan --batch DIR`` finds them (`mgc.batch.find_problems`), and the first `--per-domain` problems of each
folder run on the same batch runner (`mgc.batch.plan_problems`): each is ``mgc plan --hddl D P --format ipc``
in a child process (`--jobs` at a time on a local Dask cluster, or on the one at `--cluster`), under the
planner's ``--timeout`` (CPU seconds) and ``--max-memory`` (E306), an address-space ceiling as a safety net and
a wall-clock kill at `--wall-limit`. With `--results FOLDER` the run is resumable (``results.jsonl``; plans in
``plans/``). With ``--verifier`` (``../shared/tools/verify-ipc-plan``) every plan written is checked:
*verified* counts the plans it accepts, *refused* those it does not.

Per problem: the outcome (solved / E302 no plan / E303 nodes / E306 memory / E307 time / killed / error), the
wall and CPU seconds, the peak resident memory (the child's ``ru_maxrss``), the search nodes, which search
of the portfolio found the plan, the plan's length and the verifier's verdict. Per domain: solved, verified,
refused, median time, peak memory, median nodes. The machine and its load (``uptime``) are printed first,
because the problems run side by side on a shared machine and wall times depend on it.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
from collections import defaultdict
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from mgc.batch import PlanLimits, Problem, find_problems, plan_problems  # noqa: E402  (the runner of mgc plan --batch)

OUTCOME_COLUMN = {"no-plan": "E302", "node-limit": "E303", "memory": "E306"}
"""How the table names the outcomes of `mgc.batch.plan_problem` (the planner's codes, as the table always did)."""


def selection(root: Path, per_domain: int, only: list[str]) -> list[Problem]:
    """The first `per_domain` problems of every domain under `root`, as `mgc plan --batch` finds them
    (`mgc.batch.find_problems`, numbers compared as numbers): grouped by the folder of their domain file, the
    problems beside it first (a domain with none there, such as Robot, takes those of its subfolders)."""
    by_domain: dict[str, list[Problem]] = defaultdict(list)
    for p in find_problems(root):
        if p.domain is not None and (not only or any(o in p.problem for o in only)):
            by_domain[str(Path(p.domain).parent)].append(p)
    chosen = []
    for folder in sorted(by_domain):
        beside = [p for p in by_domain[folder] if str(Path(p.problem).parent) == folder]
        chosen += (beside or by_domain[folder])[:per_domain]
    return chosen


def _row(result: dict) -> dict:
    """A batch result line in the table's terms: track, domain folder (the folder of its domain file, so
    Robot's problems in a subfolder count as Robot's), problem file, outcome."""
    parts = result["problem"].split("/")
    home = Path(result["domain"]).parts if result.get("domain") else parts[:-1] + ["domain.hddl"]
    outcome = result["outcome"]
    if outcome == "timeout":
        outcome = "killed" if result.get("code") == "E315" else "E307"
    return dict(result, track=home[-3] if len(home) >= 3 else "", domain=home[-2] if len(home) >= 2 else "",
                problem=parts[-1], outcome=OUTCOME_COLUMN.get(outcome, outcome))


def verify(rows: list[dict], results: list[dict], root: Path, output: Path, verifier: str, jobs: int) -> None:
    """Run the competition's verifier on every plan written (the verdict into each row)."""
    def one(pair):
        row, result = pair
        verdict = subprocess.run([verifier, result["domain"], str(root / result["problem"]),
                                  str(output / result["plan_file"])], capture_output=True, text=True)
        row["verifier"] = verdict.stdout.strip()[:200]

    solved = [(row, result) for row, result in zip(rows, results) if result.get("plan_file")]
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        list(pool.map(one, solved))


def _median(values: list[float]) -> str:
    return f"{statistics.median(values):.2f}" if values else "–"


def table(results: list[dict], verifier: bool) -> str:
    """The per-domain table (Markdown)."""
    by_domain: dict[str, list[dict]] = {}
    for r in results:
        by_domain.setdefault(r["track"] + "/" + r["domain"], []).append(r)
    lines = ["| domain | problems | solved | verified | refused | median s (wall) | median s (CPU) | peak MB | "
             "median nodes | not solved |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |"]
    for name, rs in sorted(by_domain.items()):
        solved = [r for r in rs if r["outcome"] == "solved"]
        verified = [r for r in solved if r.get("verifier") == "true"]
        refused = [r for r in solved if verifier and r.get("verifier") != "true"]
        others = ", ".join(f"{r['problem']}: {r['outcome']}" for r in rs if r["outcome"] != "solved")
        nodes = [r["nodes"] for r in solved if r.get("nodes") is not None]
        lines.append(f"| {name} | {len(rs)} | {len(solved)} | {len(verified) if verifier else '–'} | "
                     f"{len(refused) if verifier else '–'} | {_median([r['wall'] for r in solved])} | "
                     f"{_median([r['cpu'] for r in solved])} | {max(r['memory_mb'] for r in rs):.0f} | "
                     f"{int(statistics.median(nodes)) if nodes else '–'} | {others} |")
    total = len(results)
    solved = sum(r["outcome"] == "solved" for r in results)
    verified = sum(r.get("verifier") == "true" for r in results)
    refused = sum(1 for r in results if r["outcome"] == "solved" and verifier and r.get("verifier") != "true")
    over = sum(r["outcome"] == "E306" for r in results)
    killed = sum(r["outcome"] == "killed" for r in results)
    lines.append(f"| **all** | {total} | {solved} ({100 * solved / max(total, 1):.0f}%) | "
                 f"{verified if verifier else '–'} | {refused if verifier else '–'} | | | "
                 f"{max((r['memory_mb'] for r in results), default=0):.0f} | | over the memory limit (E306): {over}; "
                 f"killed at --wall-limit: {killed} |")
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("dir", type=Path)
    parser.add_argument("--verifier", help="the IPC verifier wrapper (prints true / false: …)")
    parser.add_argument("--per-domain", type=int, default=3)
    parser.add_argument("--timeout", type=float, default=30.0)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--max-memory", type=int, default=4096, help="MiB, passed to mgc plan --max-memory")
    parser.add_argument("--max-nodes", type=int, default=10_000_000)
    parser.add_argument("--wall-limit", type=float, default=600.0,
                        help="wall-clock seconds after which a run is killed (the planner's --timeout is CPU time; "
                             "on a loaded machine wall time runs far ahead of it)")
    parser.add_argument("--only", action="append", default=[], help="run only domain folders with this in their path")
    parser.add_argument("--out", type=Path, help="write every result as JSON here")
    parser.add_argument("--cluster", help="a Dask scheduler's address (default: a local cluster of --jobs workers)")
    parser.add_argument("--results", type=Path,
                        help="the batch's output folder (results.jsonl and plans/), resumed by a re-run "
                             "(default: a temporary folder)")
    args = parser.parse_args()
    load = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}; load: {load}")
    print(f"{args.per_domain} problems per domain, {args.timeout:g} s each, {args.jobs} at a time, "
          f"--max-memory {args.max_memory} MiB, verifier: {args.verifier or 'none'}\n", flush=True)
    problems = selection(args.dir, args.per_domain, args.only)
    limits = PlanLimits(timeout=args.timeout, max_memory=args.max_memory, max_nodes=args.max_nodes,
                        wall_limit=args.wall_limit)

    def progress(done: int, total: int, result: dict | None) -> None:
        if result:
            print(f"[{done}/{total}] {result['problem']}: {result['outcome']}", flush=True)

    with tempfile.TemporaryDirectory() as scratch:
        output = args.results or Path(scratch)
        batch = plan_problems(problems, output, limits, cluster=args.cluster, workers=args.jobs, progress=progress)
        results = [_row(r) for r in batch.results]
        if args.verifier:
            verify(results, batch.results, args.dir.resolve(), output, args.verifier, args.jobs)
    for r in results:
        print(f"{r['track']}/{r['domain']}/{r['problem']}: {r['outcome']} wall {r.get('wall')}s cpu {r.get('cpu')}s "
              f"{r.get('memory_mb')} MB nodes {r.get('nodes')} {r.get('search', '')} {r.get('verifier', '')} "
              f"{r.get('message', '')[:160]}")
    print()
    print(table(results, bool(args.verifier)))
    load = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"\nload at the end: {load}")
    if args.out:
        args.out.write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
