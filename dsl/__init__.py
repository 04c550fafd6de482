"""The `.mg` language and its algorithms. Public entry points of the front end:

- ``load(path) -> Domain`` and ``loads(text, path="<string>") -> Domain`` raise `MgError` with every error;
- ``check_source(text, path) -> (Domain | None, [Diagnostic])`` and ``check_file(path)`` never raise.

Everything else lives in submodules (`dsl.frontend.parser`, `dsl.frontend.checker`, `dsl.core.lam`, `dsl.core.category`, `dsl.core.ir`…).
"""
from __future__ import annotations

from dsl.core.diagnostics import Diagnostic, LimitExceeded, MgError, Severity, Span
from dsl.core.ir import Domain
from dsl.frontend.loader import check_file, check_source, load, loads

__all__ = ["Diagnostic", "Domain", "LimitExceeded", "MgError", "Severity", "Span", "check_file",
           "check_source", "load", "loads"]
