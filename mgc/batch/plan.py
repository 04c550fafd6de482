"""One planning problem of a batch, run as a user runs it — ``mgc plan … --format ipc`` in a child process with
its limits enforced — and its result line.

The child runs under the planner's own limits (``--timeout`` CPU seconds, E307; ``--max-memory`` MiB, E306;
``--max-nodes``, E303) and three ceilings of the operating system that catch what those cannot: an
address-space ceiling (`MEMORY_CEILING_FACTOR`), a CPU-time ceiling and a wall-clock kill (`wall_limit`). A
child that crashes, is killed or runs out of memory is a result like any other; the batch goes on.

Outcomes (the ``outcome`` field of a result line, docs/cli.md):

======================  ==================================================================================
``solved``              a plan, verified by the planner's checker; the IPC plan is in ``plan_text``
``no-plan``             E302: no plan exists (or none within ``--max-depth``)
``node-limit``          E303: no plan within ``--max-nodes``
``memory``              E306, an out-of-memory error, or the address-space ceiling
``timeout``             E307, the CPU-time ceiling, or the wall-clock kill (E315)
``error``               the input is bad: a diagnostic located in it (E311: no domain file for the problem)
``crashed``             the child died of a signal or an internal error (E314)
======================  ==================================================================================
"""
from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import NamedTuple

from dsl.core import MgError
from dsl.hddl import parse_ipc

from mgc.batch.problems import Problem

E_NO_DOMAIN = "E311"
"""An HDDL problem of a batch has no domain file (docs/cli.md names where one is looked for)."""

E_CRASHED = "E314"
"""The child planning a problem died of a signal, or of an internal error."""

E_WALL = "E315"
"""The child planning a problem ran past its wall-clock limit and was killed."""

MEMORY_CEILING_FACTOR = 2
"""The address-space ceiling of a child is this many times ``--max-memory`` plus `MEMORY_CEILING_BASE_MB`:
address space runs well ahead of resident memory (libraries map more than they touch), so the planner's own
E306, which measures resident memory, normally comes first; the ceiling only stops a child that would
otherwise take the machine."""

MEMORY_CEILING_BASE_MB = 1024
"""Address space a child's interpreter and libraries map before planning starts (see `MEMORY_CEILING_FACTOR`)."""

WALL_FACTOR = 2.0
"""The default wall-clock limit of a child is this many times ``--timeout`` plus `WALL_GRACE` seconds:
``--timeout`` counts CPU seconds, which a loaded machine stretches in wall time; the kill only stops a child
that is stuck (waiting, or starved far beyond the load). ``--wall-limit`` sets it."""

WALL_GRACE = 60.0
"""Seconds of the default wall-clock limit for starting the interpreter and reading the problem."""

_OUTCOMES = {"E302": "no-plan", "E303": "node-limit", "E306": "memory", "E307": "timeout"}
_DIAGNOSTIC = re.compile(r"^(?P<where>.*?:\d+:\d+): error\[(?P<code>[EW]\d{3})\]: (?P<message>.*)$", re.M)


class PlanLimits(NamedTuple):
    """The limits of every problem of a batch (the options of `mgc plan`)."""

    timeout: float | None = None
    """CPU seconds (``--timeout``); None: none."""
    max_memory: int = 4096
    """MiB of resident memory (``--max-memory``)."""
    max_nodes: int | None = None
    """Search nodes (``--max-nodes``); None: the planner's default."""
    wall_limit: float | None = None
    """Wall-clock seconds before the child is killed; None: `WALL_FACTOR` × timeout + `WALL_GRACE`, or none."""
    search: str | None = None
    """``--search``; None: the planner's default (the portfolio)."""

    def wall(self) -> float | None:
        """The wall-clock limit in force."""
        if self.wall_limit is not None:
            return self.wall_limit
        return WALL_FACTOR * self.timeout + WALL_GRACE if self.timeout is not None else None


def plan_command(problem: Problem, limits: PlanLimits, json_out: str) -> list[str]:
    """The child's command line: `mgc plan` under the ceilings of `mgc.batch.limited`."""
    ceiling = MEMORY_CEILING_FACTOR * limits.max_memory + MEMORY_CEILING_BASE_MB
    cpu = int(limits.timeout * 1.5 + 10) if limits.timeout is not None else 0
    source = ["--hddl", problem.domain, problem.problem] if problem.kind == "hddl" else [problem.problem]
    command = [sys.executable, "-m", "mgc.batch.limited", str(ceiling), str(cpu), "--",
               "plan", *source, "--format", "ipc", "-o", json_out, "--max-memory", str(limits.max_memory)]
    if limits.timeout is not None:
        command += ["--timeout", f"{limits.timeout:g}"]
    if limits.max_nodes is not None:
        command += ["--max-nodes", str(limits.max_nodes)]
    if limits.search is not None:
        command += ["--search", limits.search]
    return command


def _wait(child: subprocess.Popen, seconds: float | None):
    """``(status, rusage, killed)`` of the child, killed past `seconds` of wall-clock time."""
    deadline = None if seconds is None else time.monotonic() + seconds
    pause = 0.01
    while True:
        pid, status, usage = os.wait4(child.pid, os.WNOHANG)
        if pid:
            child.returncode = os.waitstatus_to_exitcode(status)
            return status, usage, False
        if deadline is not None and time.monotonic() > deadline:
            child.kill()
            _, status, usage = os.wait4(child.pid, 0)
            child.returncode = os.waitstatus_to_exitcode(status)
            return status, usage, True
        time.sleep(pause)
        pause = min(pause * 2, 0.2)


def _failure(text: str, problem: str) -> tuple[str | None, str, str]:
    """The first error of the child's diagnostics: ``(code, "file:line:col", message)``."""
    found = _DIAGNOSTIC.search(text)
    if found:
        return found["code"], found["where"], found["message"][:1000]
    lines = [line for line in text.strip().splitlines() if line.strip()]
    return None, f"{problem}:1:1", (lines[-1] if lines else "no diagnostic")[:500]


def failure_outcome(status: int, error_text: str, problem: str) -> dict:
    """``{"outcome", "code", "where", "message"}`` of a child that ended with exit status `status` (negative: the
    signal that killed it) and wrote `error_text` on stderr (module docstring's outcomes).

    >>> failure_outcome(1, "p.hddl:3:4: error[E307]: no plan within 2 CPU seconds\\n", "p.hddl")["outcome"]
    'timeout'
    >>> failure_outcome(-9, "", "p.hddl")["message"]
    'the planner was killed by SIGKILL'
    """
    if status < 0:
        try:
            name = signal.Signals(-status).name
        except ValueError:
            name = f"signal {-status}"
        if -status == signal.SIGXCPU:
            return {"outcome": "timeout", "code": "E307", "where": problem,
                    "message": f"the planner was killed by {name} (the CPU-time ceiling)"}
        return {"outcome": "crashed", "code": E_CRASHED, "where": problem,
                "message": f"the planner was killed by {name}"}
    found, where, message = _failure(error_text, problem)
    if found in _OUTCOMES:
        outcome = _OUTCOMES[found]
    elif found == "E012" and "out of memory" in message or "MemoryError" in error_text:
        outcome, found = "memory", found or "E306"
    elif found == "E012" or found is None:
        outcome, found = "crashed", found or E_CRASHED
    else:
        outcome = "error"
    return {"outcome": outcome, "code": found, "where": where, "message": message}


def _length(plan_text: str, document: dict) -> int:
    """The plan's actions as the IPC file lists them (an HDDL goal's hidden action not counted)."""
    try:
        return len(parse_ipc(plan_text).actions)
    except MgError:
        return len(document.get("plan") or [])


def plan_problem(problem: Problem, limits: PlanLimits) -> dict:
    """Plan `problem` in a child process within `limits`: its result line (module docstring), with the IPC
    plan text in ``plan_text`` when solved. Never raises for anything the problem does."""
    base = {"problem": problem.key, "kind": problem.kind, "domain": problem.domain}
    if problem.kind == "hddl" and problem.domain is None:
        stem = Path(problem.problem).stem
        return dict(base, outcome="error", code=E_NO_DOMAIN, wall=0.0, cpu=0.0, memory_mb=0.0,
                    where=problem.problem, message=f"no domain file for the problem ({stem}-domain.hddl beside "
                            "it, or domain.hddl in its folder or one above it)")
    with tempfile.TemporaryDirectory(prefix="mgc-batch-") as tmp:
        json_out = os.path.join(tmp, "plan.json")
        environment = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1",
                           MGC_BATCH_PARENT=str(os.getpid()))
        environment.pop("MGC_TRACEBACK", None)
        started = time.monotonic()
        with open(os.path.join(tmp, "out"), "w+b") as out, open(os.path.join(tmp, "err"), "w+b") as err:
            child = subprocess.Popen(plan_command(problem, limits, json_out), stdin=subprocess.DEVNULL,
                                     stdout=out, stderr=err, env=environment)
            status, usage, killed = _wait(child, limits.wall())
            out.seek(0)
            err.seek(0)
            plan_text = out.read().decode("utf-8", errors="replace")
            error_text = err.read().decode("utf-8", errors="replace")
        result = dict(base, wall=round(time.monotonic() - started, 3),
                      cpu=round(usage.ru_utime + usage.ru_stime, 3), memory_mb=round(usage.ru_maxrss / 1024, 1))
        code = child.returncode
        if killed:
            return dict(result, outcome="timeout", code=E_WALL, where=problem.problem,
                        message=f"killed after {limits.wall():g} s of wall-clock time")
        if code == 0:
            try:
                with open(json_out, encoding="utf-8") as fh:
                    document = json.load(fh)
            except (OSError, ValueError, RecursionError):
                document = {}       # (a decomposition tree thousands of levels deep is past json's nesting limit)
            return dict(result, outcome="solved", code=None, length=_length(plan_text, document),
                        nodes=document.get("nodes"), search=document.get("search"), plan_text=plan_text)
        return dict(result, **failure_outcome(code, error_text, problem.problem))
