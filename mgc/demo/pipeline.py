"""``mgc demo``: both seed scenarios end to end on the shipped defaults, with a report.

The demo is a chain of stages, each a plain function ``stage(ctx) -> dict`` (its key numbers and files)
that raises `StageFailed` (or `MgError`) when it cannot do its job:

* ``grammars`` — every shipped grammar checks clean and compiles (`dsl.check_file`);
* teleoperation (seed 000, `mgc.demo.teleop`): ``command`` → ``plan`` → ``execution``;
* assembly (seed 001, `mgc.demo.assembly`): ``recordings`` → ``vision`` → ``learning`` → ``verification``
  → ``reenactment``.

A stage runs only when the stages it depends on succeeded; otherwise it is marked ``skipped``. The
summary (`DemoResult.summary()`, what ``--format json`` prints) lists every stage with its status, key
numbers, message and files; the report directory (`mgc.report`) holds ``report.html``, ``summary.json`` and
the JSON and PNG files behind them, all written atomically.
"""
from __future__ import annotations

import time
import traceback
from typing import Callable

from dsl import check_file
from dsl.compiled import domain_to_json
from dsl.core import MgError, Severity

from mgc.demo import assembly as asm
from mgc.demo import teleop as tele
from mgc.demo.context import DemoContext, DemoOptions, DemoResult, Stage, StageFailed, StageOutcome
from mgc.output import format_diagnostic
from mgc.progress import Progress
from mgc.report import write_report


# ------------------------------------------------------------------------------------------ stage 0


def stage_grammars(ctx: DemoContext) -> dict:
    """Check and compile every grammar of the grammars folder into ``DIR/grammars/NAME.json``."""
    files = ctx.options.grammar_files()
    if not files:
        raise StageFailed(f"no .mg file in {ctx.options.grammar()}")
    checked, failed, details = [], [], []
    bar = ctx.progress.bar("checking grammars")
    for i, path in enumerate(files):
        bar(i, len(files), path.name)
        domain, diagnostics = check_file(path)
        errors = [d for d in diagnostics if d.severity == Severity.ERROR]
        details.extend(format_diagnostic(d) for d in diagnostics)
        if domain is None:
            failed.append({"file": str(path), "errors": len(errors),
                           "first": format_diagnostic(errors[0]).splitlines()[0] if errors else None})
            continue
        doc = domain_to_json(domain)
        target = ctx.write_json(f"grammars/{path.stem}.json", doc)
        checked.append({"file": str(path), "compiled": target, "operators": len(doc["operators"]),
                        "methods": len(doc["methods"]), "lexicon": len(doc["lexicon"]),
                        "automata": len(doc["automata"]), "grammars": len(doc["grammars"]),
                        "claims": len(doc["claims"])})
    bar(len(files), len(files), "done")
    data = {"files": len(files), "checked": checked, "failed": failed}
    if failed:
        raise StageFailed(f"{len(failed)} of {len(files)} grammars do not check: "
                          + "; ".join(f["first"] or f["file"] for f in failed), details, data)
    return data


def stages() -> tuple[Stage, ...]:
    """The demo's stages in order, with their dependencies."""
    return (
        Stage("grammars", "setup", "Check and compile every shipped grammar", (), stage_grammars),
        Stage("command", "teleoperation", "Parse the operator's command (CCG)", ("grammars",), tele.stage_command),
        Stage("plan", "teleoperation", "Plan it (HTN, verified)", ("command",), tele.stage_plan),
        Stage("execution", "teleoperation", "Execute on the simulated arm and recognize", ("plan",),
              tele.stage_execution),
        Stage("recordings", "assembly", "Record the three Fig. 8 demonstrations (synthetic RGBD)", ("grammars",),
              asm.stage_recordings),
        Stage("vision", "assembly", "Read connection symbols from the recordings", ("recordings",),
              asm.stage_vision),
        Stage("learning", "assembly", "Learn the task automaton (regex → NFA → minimum DFA)", ("vision",),
              asm.stage_learning),
        Stage("verification", "assembly", "Verify the learned automaton and the Motion Grammars",
              ("learning",), asm.stage_verification),
        Stage("reenactment", "assembly", "Reenact the assembly on the simulated arm", ("verification",),
              asm.stage_reenactment),
    )


HINT = "run `mgc demo --verbose` to see more"


def run_demo(options: DemoOptions, progress: Progress | None = None,
             on_stage: Callable[[StageOutcome], None] | None = None) -> DemoResult:
    """Run every stage (skipping those whose dependencies failed), then write the report directory."""
    progress = progress or Progress(enabled=False)
    ctx = DemoContext(options, progress)
    started = time.perf_counter()
    outcomes: list[StageOutcome] = []
    status: dict[str, str] = {}
    for stage in stages():
        blocked = [n for n in stage.needs if status.get(n) != "ok"]
        t0 = time.perf_counter()
        if blocked:
            outcome = StageOutcome(stage.name, stage.part, stage.title, "skipped", 0.0,
                                   message=f"skipped: needs stage {', '.join(blocked)}")
        else:
            outcome = _run_stage(stage, ctx, t0)
        status[stage.name] = outcome.status
        if outcome.status == "ok":
            ctx.results[stage.name] = outcome.data
        outcomes.append(outcome)
        if on_stage is not None:
            on_stage(outcome)
    seconds = time.perf_counter() - started
    files = {"report": str(options.out / "report.html"), "summary": str(options.out / "summary.json")}
    result = DemoResult(options, tuple(outcomes), seconds, files)
    write_report(result, ctx.results)
    return result


def _run_stage(stage: Stage, ctx: DemoContext, t0: float) -> StageOutcome:
    def failed(message: str, details: list[str], data: dict | None = None) -> StageOutcome:
        return StageOutcome(stage.name, stage.part, stage.title, "failed", time.perf_counter() - t0,
                            {k: v for k, v in (data or {}).items() if not k.startswith("_")},
                            f"stage {stage.name} failed: {message} "
                            f"({'details below' if ctx.options.verbose else HINT})", tuple(details))

    try:
        data = stage.run(ctx)
    except StageFailed as exc:
        return failed(exc.message, exc.details, exc.data)
    except MgError as exc:
        lines = [format_diagnostic(d) for d in exc.diagnostics]
        first = lines[0].splitlines()[0] if lines else str(exc)
        return failed(first, lines)
    except Exception as exc:  # a bug in a stage must not hide the others, nor reach the user as a traceback
        return failed(f"internal error {type(exc).__name__}: {exc}", traceback.format_exc().splitlines())
    return StageOutcome(stage.name, stage.part, stage.title, "ok", time.perf_counter() - t0, data)
