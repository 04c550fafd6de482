"""The `.mg` language and its algorithms (DESIGN.md, "Layout"): `dsl.core` holds the shared values, `dsl.frontend`
reads and checks `.mg` files, and one subpackage per algorithm family sits above them (`dsl.htn`, `dsl.ccg`,
`dsl.recognize`, `dsl.automata`, `dsl.learn`, `dsl.cfg`, `dsl.mg`, `dsl.assembly`, `dsl.hddl`, …).

Public names (the front end's entry points and the values they return):

- `load`: ``load(path) -> Domain``, raising `MgError` with every error of the file
- `loads`: ``loads(text, path="<string>") -> Domain``, the same from text
- `check_source`: ``check_source(text, path) -> (Domain | None, [Diagnostic])``, never raises
- `check_file`: ``check_file(path) -> (Domain | None, [Diagnostic])``, never raises
- `Domain`: the checked Domain IR of one `.mg` file
- `Diagnostic`: one error or warning with its code, message and `Span`
- `Severity`: error, warning or note
- `Span`: a source range (1-based line and column in code points)
- `MgError`: an exception carrying every diagnostic of a failed step
- `LimitExceeded`: an `MgError` raised when a documented limit is reached
"""
from __future__ import annotations

from dsl.core import Diagnostic, Domain, LimitExceeded, MgError, Severity, Span
from dsl.frontend import check_file, check_source, load, loads

__all__ = ["Diagnostic", "Domain", "LimitExceeded", "MgError", "Severity", "Span", "check_file",
           "check_source", "load", "loads"]
