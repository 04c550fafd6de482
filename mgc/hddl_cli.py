"""What `mgc plan` needs for HDDL: ``--hddl DOMAIN PROBLEM`` loading and ``--format ipc`` rendering.

Kept out of `mgc/commands/plan.py` so that the plan command stays thin: it asks `load_domain` for the domain
(from a `.mg` file, or from HDDL files through `dsl.hddl`) and `render_ipc` for the IPC 2020 plan text.
"""
from __future__ import annotations

from dsl.core import MgError, Span, error
from dsl.hddl import Imported, format_ipc, parse_ipc, read_hddl, to_document

from mgc.output import print_diagnostics


def load_domain(args):
    """``(domain, imported | None)`` for `mgc plan`: `args.hddl` (two paths) or `args.file` (a `.mg`)."""
    import dsl

    hddl = getattr(args, "hddl", None)
    if hddl and args.file:
        raise MgError(error("E301", "give either FILE.mg or --hddl DOMAIN PROBLEM, not both",
                            Span.unknown("<command line>")))
    if hddl:
        imported = read_hddl(hddl[0], hddl[1])
        print_diagnostics(imported.warnings)
        return imported.domain, imported
    if not args.file:
        raise MgError(error("E301", "give FILE.mg or --hddl DOMAIN.hddl PROBLEM.hddl", Span.unknown("<command line>")))
    return dsl.load(args.file), None


def render_ipc(found, imported: Imported | None, domain=None) -> str:
    """The plan in the IPC 2020 format, with HDDL spellings when the domain came from HDDL."""
    if imported is None:
        return format_ipc(found, top=domain.top_task if domain is not None else None)
    return format_ipc(found, imported.hddl, [imported.goal_action] if imported.goal_action else [],
                      imported.domain.top_task)


def ipc_document(text: str, path: str, domain, imported: Imported | None) -> dict:
    """The plan document of an IPC-format plan file, for `mgc plan --check` (E957/E958 when it does not fit)."""
    ipc = parse_ipc(text, path)
    if imported is None:
        return to_document(ipc, domain, file=path)
    return to_document(ipc, domain, rename=imported.mg, hidden=[imported.goal_action] if imported.goal_action else [],
                       file=path)
