"""HDDL files in: `read_hddl` (domain and problem paths → `Imported`) and `hddl_to_mg` (the same, written as
`.mg` source that the front end has checked: ``mgc import-hddl``)."""
from __future__ import annotations

from pathlib import Path

from dsl.core import MgError, Span, error
from dsl.frontend import loads
from dsl.hddl.reader import Imported, import_hddl
from dsl.hddl.to_mg import write_mg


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
    imported = read_hddl(domain_path, problem_path)
    sources = f"{domain_path}" + (f" and {problem_path}" if problem_path else "")
    text = write_mg(imported.domain, header=f"imported from HDDL: {sources} (mgc import-hddl)")
    loads(text, f"<import of {domain_path}>")        # the output must pass `mgc check`
    return text, imported
