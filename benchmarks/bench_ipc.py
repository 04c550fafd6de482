"""`mgc plan` on the IPC 2020 HTN benchmarks as an HDDL user runs it: the first problems of every domain, each
checked by the competition's own verifier.

Usage: ``.venv/bin/python benchmarks/bench_ipc.py DIR [--verifier PATH] [--per-domain 3] [--timeout 30]
[--jobs 2] [--max-memory 4096] [--only NAME] [--out results.json]``.

DIR holds domain folders (``DIR/total-order/Transport/…`` or ``DIR/Transport/…``; on the development machines
``../shared/ipc2020/``, never copied into the project). In each folder the problems are the ``.hddl`` files
whose name does not contain ``domain``, sorted with numbers as numbers (those of its subfolders when there are none beside its
``domain.hddl``); each takes ``<problem>-domain.hddl`` when there is one, else the folder's ``domain.hddl``. The first `--per-domain` problems of each folder run through ``mgc plan --hddl D P --format
ipc --timeout T`` (a subprocess each, `--jobs` at a time), with an address-space ceiling twice `--max-memory`
as a safety net under the planner's own E306 limit, and a wall-clock kill at `--wall-limit` (the planner's own
``--timeout`` counts CPU seconds). With ``--verifier`` (``../shared/tools/verify-ipc-plan``)
every plan printed is checked: *verified* counts the plans it accepts, *refused* those it does not.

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
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MGC = [sys.executable, "-m", "mgc"]


def _natural(path: Path) -> list:
    """Sort key: numbers in the path compared as numbers (``pfile_60_120`` before ``pfile_100_200``)."""
    return [int(x) if x.isdigit() else x for x in re.split(r"(\d+)", str(path))]


def instances(folder: Path, per_domain: int) -> list[tuple[Path, Path]]:
    """The first `per_domain` (domain, problem) pairs of a domain folder. A folder with a domain file but no
    problem beside it takes its problems from its subfolders (Robot keeps its instances in
    ``further-instances-not-used-in-ipc/``), so that every domain counts."""
    problems = sorted((p for p in folder.glob("*.hddl") if "domain" not in p.name.lower()), key=_natural)
    if not problems and (folder / "domain.hddl").exists():
        problems = sorted((p for p in folder.glob("*/**/*.hddl") if "domain" not in p.name.lower()), key=_natural)
    out = []
    for p in problems:
        own = p.parent / f"{p.stem}-domain.hddl"
        domain = own if own.exists() else folder / "domain.hddl"
        if domain.exists():
            out.append((domain, p))
    return out[:per_domain]


def domain_folders(root: Path) -> list[Path]:
    """Every folder under `root` that holds .hddl files (one level or two: ``track/domain``)."""
    found = sorted({p.parent for p in root.glob("*/*.hddl")} | {p.parent for p in root.glob("*/*/*.hddl")})
    return [f for f in found if instances(f, 1)]


def run_one(domain: Path, problem: Path, args) -> dict:
    """One problem through `mgc plan` in a subprocess: outcome, times, memory, nodes, verdict."""
    with tempfile.TemporaryDirectory() as tmp:
        plan_file, json_file = Path(tmp) / "plan.txt", Path(tmp) / "plan.json"
        ceiling = 2 * args.max_memory << 20

        def limit() -> None:                # (in the child) a safety net under the planner's own E306
            resource.setrlimit(resource.RLIMIT_AS, (ceiling, ceiling))

        command = MGC + ["plan", "--hddl", str(domain), str(problem), "--format", "ipc", "-o", str(json_file),
                         "--timeout", str(args.timeout), "--max-memory", str(args.max_memory),
                         "--max-nodes", str(args.max_nodes)]
        started = time.monotonic()
        with open(plan_file, "w") as out, open(Path(tmp) / "err.txt", "w") as err:
            child = subprocess.Popen(command, stdout=out, stderr=err, preexec_fn=limit, cwd=ROOT)
            try:
                _, status, usage = _wait(child, args.wall_limit)
            except TimeoutError:
                child.kill()
                _, status, usage = os.wait4(child.pid, 0)
                status = -9
        wall = time.monotonic() - started
        code = os.waitstatus_to_exitcode(status) if status != -9 else -9
        error_text = (Path(tmp) / "err.txt").read_text(errors="replace")
        result = {"domain": domain.parent.name, "problem": problem.name, "wall": round(wall, 2),
                  "cpu": round(usage.ru_utime + usage.ru_stime, 2), "memory_mb": round(usage.ru_maxrss / 1024, 1)}
        if code == 0:
            document = json.loads(json_file.read_text())
            result.update(outcome="solved", nodes=document.get("nodes"), search=document.get("search"),
                          length=len(document.get("plan") or []), ground=document.get("ground"))
            if args.verifier:
                verdict = subprocess.run([args.verifier, str(domain), str(problem), str(plan_file)],
                                         capture_output=True, text=True)
                result["verifier"] = verdict.stdout.strip()[:200]
        elif code < 0:
            result["outcome"] = "killed"
        else:
            found = next((c for c in ("E302", "E303", "E306", "E307", "E308", "E952", "E953") if c in error_text),
                         None)
            result["outcome"] = found or "error"
            result["message"] = error_text.strip().splitlines()[0][:300] if error_text.strip() else ""
        return result


def _wait(child: subprocess.Popen, seconds: float):
    """`os.wait4` of the child with a deadline (TimeoutError past it)."""
    deadline = time.monotonic() + seconds
    while True:
        pid, status, usage = os.wait4(child.pid, os.WNOHANG)
        if pid:
            child.returncode = status
            return pid, status, usage
        if time.monotonic() > deadline:
            raise TimeoutError
        time.sleep(0.05)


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
    args = parser.parse_args()
    load = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}; load: {load}")
    print(f"{args.per_domain} problems per domain, {args.timeout:g} s each, {args.jobs} at a time, "
          f"--max-memory {args.max_memory} MiB, verifier: {args.verifier or 'none'}\n", flush=True)
    jobs = []
    for folder in domain_folders(args.dir):
        if args.only and not any(o in str(folder) for o in args.only):
            continue
        for domain, problem in instances(folder, args.per_domain):
            jobs.append((folder, domain, problem))
    results = []

    def work(job):
        folder, domain, problem = job
        r = run_one(domain, problem, args)
        r["track"] = folder.parent.name if folder.parent != args.dir else ""
        line = f"{r['track']}/{r['domain']}/{r['problem']}: {r['outcome']} wall {r['wall']}s cpu {r['cpu']}s " \
               f"{r['memory_mb']} MB nodes {r.get('nodes')} {r.get('search', '')} {r.get('verifier', '')} " \
               f"{r.get('message', '')[:160]}"
        print(line, flush=True)
        return r

    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(work, jobs))
    print()
    print(table(results, bool(args.verifier)))
    load = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"\nload at the end: {load}")
    if args.out:
        args.out.write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
