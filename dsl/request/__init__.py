"""The operator's request → the task network to plan: a CCG command, task terms, or the file's ``init tasks``
(one function for ``mgc parse``, ``mgc plan``, ``mgc run`` and the teleoperation session).

Public names:

- `task_request`: resolve a command, task terms or the file's initial network against a domain (never raises)
- `TaskRequest`: the resolved request: network, origin, the command's parse, diagnostics; ``require()``
- `COMMAND_LINE`: the place named by diagnostics about the request itself
"""
from __future__ import annotations

from .request import COMMAND_LINE, TaskRequest, task_request

__all__ = ["COMMAND_LINE", "TaskRequest", "task_request"]
