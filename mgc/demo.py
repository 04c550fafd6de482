"""``mgc demo``: the product on the shipped defaults. For now it checks and compiles every shipped grammar
(later steps add parsing, planning, recognition and simulation) and reports what it did."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import grammars
from dsl import check_file
from dsl.diagnostics import Severity
from dsl.serialize import domain_to_json

from .output import atomic_write, format_diagnostic

DEFAULT_OUT = "mgc-demo"


def check_and_compile_shipped(out_dir: str | Path = DEFAULT_OUT, stream=None) -> int:
    """Check and compile each `grammars.shipped_grammars()` file into `out_dir`/NAME.json; 0 when all pass."""
    stream = stream or sys.stdout
    out = Path(out_dir)
    failed = 0
    files = grammars.shipped_grammars()
    stream.write(f"mgc demo: checking and compiling the {len(files)} shipped grammars\n")
    for path in files:
        domain, diagnostics = check_file(path)
        for d in diagnostics:
            sys.stderr.write(format_diagnostic(d) + "\n")
        if domain is None:
            failed += 1
            errors = sum(d.severity == Severity.ERROR for d in diagnostics)
            stream.write(f"  {path.name}: {errors} error(s)\n")
            continue
        doc = domain_to_json(domain)
        target = out / f"{path.stem}.json"
        atomic_write(target, json.dumps(doc, ensure_ascii=False, indent=2) + "\n")
        stream.write(f"  {path.name}: checked, compiled to {target} ({len(doc['operators'])} operators, "
                     f"{len(doc['methods'])} methods, {len(doc['lexicon'])} lexicon entries, "
                     f"{len(doc['automata'])} automata, {len(doc['grammars'])} grammars, "
                     f"{len(doc['claims'])} claims)\n")
    stream.write("mgc demo: all shipped grammars check clean\n" if not failed else
                 f"mgc demo: {failed} shipped grammar(s) failed\n")
    return 1 if failed else 0
