"""The planning problems under a folder, as `mgc plan --batch DIR` and `benchmarks/bench_ipc.py` find them.

- **HDDL** (the IPC's layout): every ``.hddl`` file whose name does not contain ``domain`` is a problem. Its
  domain is, in this order: ``<problem>-domain.hddl`` beside it (the IPC's per-problem domains), for a problem
  named ``X-problem.hddl`` the file ``X-domain.hddl`` beside it, else the nearest ``domain.hddl`` in its folder or
  a folder above it, up to DIR (the IPC keeps extra instances in a subfolder of the domain's). A problem with
  none of these is still listed (``domain`` None): its result is the error E311, located at the problem.
- **.mg**: every ``.mg`` file whose domain has an initial network (``init tasks …``); a file that does not load
  is listed too (its result carries the front end's located errors), one without ``init tasks`` is not a
  problem and is left out.

Folders whose name starts with a dot are not entered; symbolic links to folders are not followed (a loop of
links cannot make the walk endless). Problems are listed in order of their path relative to DIR, which is their
key in the results file, with numbers compared as numbers (``p2`` before ``p10``: `natural_key`).

    >>> import tempfile, pathlib
    >>> root = pathlib.Path(tempfile.mkdtemp())
    >>> for name in ("t/domain.hddl", "t/p01.hddl", "t/more/p02.hddl", "u/lights-domain.hddl",
    ...              "u/lights-problem.hddl", "v/p03.hddl"):
    ...     (root / name).parent.mkdir(parents=True, exist_ok=True); _ = (root / name).write_text("")
    >>> [(p.key, p.domain and pathlib.Path(p.domain).relative_to(root).as_posix()) for p in find_problems(root)]
    [('t/more/p02.hddl', 't/domain.hddl'), ('t/p01.hddl', 't/domain.hddl'), ('u/lights-problem.hddl', 'u/lights-domain.hddl'), ('v/p03.hddl', None)]
"""
from __future__ import annotations

import os
import re
from pathlib import Path
from typing import NamedTuple

from dsl.core import MgError, Span, error, os_error_text

E_FOLDER = "E310"
"""``--batch DIR``: DIR is not a readable folder, or holds no problem."""


def natural_key(text: str) -> tuple:
    """Sort key comparing the runs of digits in `text` as numbers.

    >>> sorted(["pfile_100_200", "pfile_60_120", "p10", "p9"], key=natural_key)
    ['p9', 'p10', 'pfile_60_120', 'pfile_100_200']
    """
    return tuple((0, int(x), "") if x.isdigit() else (1, 0, x) for x in re.split(r"(\d+)", text) if x)


class Problem(NamedTuple):
    """One planning problem of a batch."""

    key: str
    """Its path relative to the batch folder, with ``/``: the key of its line in the results file."""
    kind: str
    """``hddl`` or ``mg``."""
    problem: str
    """The HDDL problem file, or the ``.mg`` file (an absolute path)."""
    domain: str | None
    """The HDDL domain file (absolute), or None: a ``.mg`` file, or an HDDL problem whose domain was not found."""


def _files(root: Path) -> list[Path]:
    """Every file under `root`, hidden folders skipped, links to folders not followed."""
    found: list[Path] = []
    errors: list[OSError] = []
    for folder, dirs, files in os.walk(root, onerror=errors.append):
        dirs[:] = sorted(d for d in dirs if not d.startswith("."))
        found.extend(Path(folder) / f for f in files)
    if errors and not found and errors[0].filename == str(root):
        raise MgError(error(E_FOLDER, f"cannot read the batch folder {root}: {os_error_text(errors[0])}",
                            Span.unknown("<command line>")))
    return found


def hddl_domain(problem: Path, root: Path) -> Path | None:
    """The domain file of the HDDL `problem` (the module's rules), or None."""
    candidates = [problem.with_name(f"{problem.stem}-domain.hddl")]
    if problem.stem.endswith("-problem"):
        candidates.append(problem.with_name(problem.stem[: -len("problem")] + "domain.hddl"))
    folder = problem.parent
    while True:
        candidates.append(folder / "domain.hddl")
        if folder == root or root not in folder.parents:
            break
        folder = folder.parent
    return next((c for c in candidates if c.is_file()), None)


def _has_initial_network(path: Path) -> bool:
    """True when the .mg file declares ``init tasks`` — or does not load (its errors are then its result)."""
    import dsl

    try:
        return dsl.load(str(path)).network is not None
    except MgError:
        return True


def find_problems(root: str | os.PathLike) -> list[Problem]:
    """The problems under the folder `root` (the module's rules), sorted by key; E310 when `root` is not a
    readable folder (an empty list is the caller's to judge)."""
    where = Path(root)
    if not where.is_dir():
        what = "does not exist" if not where.exists() else "is not a folder"
        raise MgError(error(E_FOLDER, f"the batch folder {where} {what}", Span.unknown("<command line>")))
    base = Path(os.path.abspath(where))
    problems: list[Problem] = []
    for path in _files(base):
        name = path.name.lower()
        key = path.relative_to(base).as_posix()
        if name.endswith(".hddl") and "domain" not in name:
            domain = hddl_domain(path, base)
            problems.append(Problem(key, "hddl", str(path), str(domain) if domain else None))
        elif name.endswith(".mg") and _has_initial_network(path):
            problems.append(Problem(key, "mg", str(path), None))
    return sorted(problems, key=lambda p: natural_key(p.key))
