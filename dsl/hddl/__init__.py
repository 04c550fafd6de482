"""HDDL interop (Höller et al., AAAI 2020): the IPC fragment read into the Domain IR, `.mg` written from it,
HDDL written back from `.mg`, and the IPC 2020 HTN plan format.

Public entry points:

``read_hddl(domain_path, problem_path=None) -> Imported`` — files → `Imported` (``.domain`` is a Domain IR in
    the shape the `.mg` checker builds, whose ``network`` is the problem's ``:htn``; ``.warnings``; ``.hddl(name)`` the HDDL spelling).
``import_hddl(domain_text, problem_text, domain_file, problem_file) -> Imported`` — the same from text.
``write_mg(domain) -> str`` — `.mg` source; ``hddl_to_mg(domain_path, problem_path)`` reads, writes and checks
    it with the `.mg` front end (``mgc import-hddl``).
``export_hddl(domain, strict=False, network=None) -> Exported`` — HDDL domain and problem text, the problem's
    ``:htn`` being `network` or the domain's ``init tasks``, read back before it is returned (``mgc export-hddl``).
``format_ipc(plan, hddl, hidden) -> str`` / ``parse_ipc(text, file) -> IpcPlan`` /
    ``to_document(ipc, domain, network, rename, hidden) -> dict`` — the IPC plan format and back to a plan
    document `dsl.htn.checker.check_plan` checks.

Public names:

- `read_hddl`: Read an HDDL domain file and (optionally) a problem file
- `import_hddl`: The Domain IR of an HDDL domain and (optionally) problem
- `Imported`: The imported domain, warnings, and the HDDL spelling of each `.mg` name (for HDDL-facing output)
- `GOAL_ACTION`: The primitive action that stands for a problem's ``:goal`` (its precondition), last in the network
- `write_mg`: `.mg` source for the domain's STRIPS/HTN declarations (and its initial network)
- `format_ipc`: A verified `dsl.htn.Plan` in the IPC format (see the module docstring)
- `parse_ipc`: Read the IPC format (text before ``==>`` and after ``<==`` is ignored, as the verifier does)
- `to_document`: The plan document (`mgc plan --format json` shape) of a parsed IPC plan, for `dsl.htn.checker`
- `IpcPlan`: a plan in the IPC 2020 HTN format, parsed
- `export_hddl`: HDDL domain and problem text for `domain`
- `Exported`: the HDDL domain and problem text of an export, with warnings
- `hddl_to_mg`: `.mg` source for an HDDL domain and problem, already checked by the `.mg` front end (`dsl.loads`), with the import's warnings
"""
from __future__ import annotations

from .export import export_hddl, Exported
from .files import hddl_to_mg, read_hddl
from .ipc import format_ipc, IpcPlan, parse_ipc, to_document
from .reader import GOAL_ACTION, import_hddl, Imported
from .to_mg import write_mg

__all__ = [
    "export_hddl", "Exported", "format_ipc", "GOAL_ACTION", "hddl_to_mg", "import_hddl", "Imported",
    "IpcPlan", "parse_ipc", "read_hddl", "to_document", "write_mg",
]
