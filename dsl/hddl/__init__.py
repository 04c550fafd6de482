"""HDDL interop (Höller et al., AAAI 2020): the IPC fragment read into the Domain IR, `.mg` written from it,
HDDL written back from `.mg`, and the IPC 2020 HTN plan format.

Public entry points:

``read_hddl(domain_path, problem_path=None) -> Imported`` — files → `Imported` (``.domain`` is a Domain IR in
    the shape the `.mg` checker builds, whose ``network`` is the problem's ``:htn``; ``.warnings``; ``.hddl(name)`` the HDDL spelling).
``import_hddl(domain_text, problem_text, domain_file, problem_file) -> Imported`` — the same from text.
``write_mg(domain) -> str`` — `.mg` source; ``hddl_to_mg(domain_path, problem_path)`` reads, writes and checks
    it with the `.mg` front end (``mgc import-hddl``).
``export_hddl(domain, strict=False) -> Exported`` — HDDL domain and problem text (``mgc export-hddl``).
``format_ipc(plan, hddl, hidden) -> str`` / ``parse_ipc(text, file) -> IpcPlan`` /
    ``to_document(ipc, domain, network, rename, hidden) -> dict`` — the IPC plan format and back to a plan
    document `dsl.htn.checker.check_plan` checks.
"""
from __future__ import annotations

from pathlib import Path

from dsl.core.diagnostics import MgError, Span, error
from dsl.hddl.export import Exported, export_hddl
from dsl.hddl.ipc import IpcPlan, format_ipc, parse_ipc, to_document
from dsl.hddl.reader import GOAL_ACTION, Imported, import_hddl
from dsl.hddl.to_mg import write_mg

__all__ = ["read_hddl", "import_hddl", "Imported", "GOAL_ACTION", "write_mg", "format_ipc", "parse_ipc",
           "to_document", "IpcPlan", "export_hddl", "Exported", "hddl_to_mg"]


def _read(path: str) -> str:
    try:
        return Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise MgError(error("E950", f"cannot read {path}: {exc.strerror}", Span.unknown(path))) from None
    except UnicodeDecodeError:
        raise MgError(error("E950", f"{path} is not valid UTF-8", Span.unknown(path))) from None


def read_hddl(domain_path: str, problem_path: str | None = None) -> Imported:
    """Read an HDDL domain file and (optionally) a problem file; see `import_hddl`."""
    problem = _read(problem_path) if problem_path is not None else None
    return import_hddl(_read(domain_path), problem, str(domain_path), str(problem_path or "<problem>"))


def hddl_to_mg(domain_path: str, problem_path: str | None = None) -> tuple[str, Imported]:
    """`.mg` source for an HDDL domain and problem, already checked by the `.mg` front end (`dsl.loads`),
    with the import's warnings; what ``mgc import-hddl`` writes."""
    from dsl.frontend.loader import loads

    imported = read_hddl(domain_path, problem_path)
    sources = f"{domain_path}" + (f" and {problem_path}" if problem_path else "")
    text = write_mg(imported.domain, header=f"imported from HDDL: {sources} (mgc import-hddl)")
    loads(text, f"<import of {domain_path}>")        # the output must pass `mgc check`
    return text, imported
