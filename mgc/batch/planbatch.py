"""`mgc plan --batch DIR`: every problem under DIR (`find_problems`) planned by `plan_problem` on the batch
runner, into an output folder that a re-run resumes:

- ``OUT/results.jsonl``: one line per problem as it finishes (`plan_problem`'s result without the plan text,
  plus ``plan_file``); problems already in it are skipped by a re-run;
- ``OUT/plans/KEY.plan``: the IPC 2020 plan of each solved problem (``KEY`` is the problem's path under DIR),
  written atomically before its line is appended, so a line that says ``solved`` always has its plan.
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import NamedTuple, Sequence

from dsl.core import MgError, Span, atomic_write, ensure_folder, error

from mgc.batch.plan import PlanLimits, plan_problem
from mgc.batch.problems import E_FOLDER, Problem, find_problems
from mgc.batch.results import ResultsLog
from mgc.batch.runner import CONNECT_TIMEOUT, Progress, run_batch

RESULTS_FILE = "results.jsonl"
"""The results file's name in the output folder."""

PLANS_FOLDER = "plans"
"""The folder of the IPC plan files in the output folder."""


class PlanBatch(NamedTuple):
    """What `plan_batch` did."""

    results: list[dict]
    """One result per problem, in key order (earlier runs' and this run's)."""
    skipped: int
    """Problems whose results were already in the results file."""
    output: Path
    """The output folder."""


def _plan(argument: tuple[Problem, PlanLimits]) -> dict:
    """The runner's task: one problem (a module-level function, so that Dask workers can import it)."""
    return plan_problem(*argument)


def plan_batch(root: str | os.PathLike, output: str | os.PathLike, limits: PlanLimits = PlanLimits(), *,
               cluster: str | None = None, workers: int | None = None, progress: Progress | None = None,
               connect_timeout: float = CONNECT_TIMEOUT) -> PlanBatch:
    """Plan every problem under `root` into the folder `output` (module docstring), on the Dask cluster at
    `cluster` or a local one of `workers`. E310 when `root` is not a folder or holds no problem."""
    problems = find_problems(root)
    if not problems:
        raise MgError(error(E_FOLDER, f"the batch folder {root} holds no problem (.hddl problems with their "
                                      "domain, or .mg files with init tasks)", Span.unknown("<command line>")))
    return plan_problems(problems, output, limits, cluster=cluster, workers=workers, progress=progress,
                         connect_timeout=connect_timeout)


def plan_problems(problems: Sequence[Problem], output: str | os.PathLike, limits: PlanLimits = PlanLimits(), *,
                  cluster: str | None = None, workers: int | None = None, progress: Progress | None = None,
                  connect_timeout: float = CONNECT_TIMEOUT) -> PlanBatch:
    """Plan the chosen `problems` into the folder `output`, as `plan_batch` does (a benchmark's selection)."""
    folder = ensure_folder(output)
    log = ResultsLog.open(folder / RESULTS_FILE, key="problem")

    def record(result: dict) -> dict:
        text = result.pop("plan_text", None)
        if text is not None:
            relative = f"{PLANS_FOLDER}/{result['problem']}.plan"
            atomic_write(folder / relative, text)
            result["plan_file"] = relative
        return result

    run = run_batch([(p.key, (p, limits)) for p in problems], _plan, log, cluster=cluster, workers=workers,
                    processes=False, progress=progress, record=record, connect_timeout=connect_timeout)
    return PlanBatch(run.results, run.skipped, folder)
