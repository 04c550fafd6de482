"""Batches that outgrow one run: many planning problems (`mgc plan --batch DIR`, `benchmarks/bench_ipc.py`) or
recordings (`mgc learn --rgbd`) on a Dask cluster, with progress and a results file that a re-run resumes.

Public names:

- `run_batch`: run a task on every item not yet in the results file, on a Dask cluster or a local one
- `BatchRun`: what a batch did: every result in item order, how many were skipped and run
- `dask_client`: a Dask client of the scheduler at an address, or of a local cluster for the block
- `CONNECT_TIMEOUT`: seconds to wait for a scheduler before E312
- `ResultsLog`: an open results file: the results in it by key, and `append`
- `read_results`: the results recorded in a results file (a torn last line ignored)
- `Problem`: one planning problem of a batch (key, kind, problem file, domain file)
- `find_problems`: the HDDL and `.mg` problems under a folder, sorted by key
- `hddl_domain`: the domain file of an HDDL problem, or None
- `PlanLimits`: the per-problem limits of a planning batch
- `plan_problem`: plan one problem in a child process within its limits: its result line
- `plan_batch`: plan every problem under a folder into a results file and IPC plan files
- `plan_problems`: plan chosen problems into a results file and IPC plan files (a benchmark's selection)
- `symbols_batch`: the connection symbols of many RGBD recordings on the runner, resumable (`mgc learn --rgbd`)
- `RecordingSymbols`: one recording's symbols and frames, as the learner needs them
- `PlanBatch`: what `plan_batch` did: the results, how many were skipped, the output folder
"""
from mgc.batch.plan import PlanLimits, plan_problem
from mgc.batch.planbatch import PlanBatch, plan_batch, plan_problems
from mgc.batch.problems import Problem, find_problems, hddl_domain
from mgc.batch.recordings import RecordingSymbols, symbols_batch
from mgc.batch.results import ResultsLog, read_results
from mgc.batch.runner import CONNECT_TIMEOUT, BatchRun, dask_client, run_batch

__all__ = ["BatchRun", "CONNECT_TIMEOUT", "PlanBatch", "PlanLimits", "Problem", "ResultsLog", "dask_client",
           "find_problems", "hddl_domain", "plan_batch", "plan_problem", "plan_problems", "read_results", "RecordingSymbols", "run_batch",
           "symbols_batch"]
