"""``python -m mgc.batch.limited MB SECONDS -- ARGS…``: `mgc ARGS…` under an address-space ceiling of MB MiB and a
CPU-time ceiling of SECONDS (0: none), set in the child itself before anything is imported.

The batch runner starts each problem this way rather than with ``preexec_fn``, which is unsafe in a process
with threads (a Dask worker has several). The ceilings are a safety net under the planner's own limits
(``--max-memory``, E306; ``--timeout``, E307): a problem that passes them dies alone, and its result says so.
On Linux the child also asks to be killed when the thread that started it ends (``PR_SET_PDEATHSIG``), so a
batch killed outright leaves no planner running on: its problems in flight are lost, nothing else.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import os
import resource
import signal
import sys

PR_SET_PDEATHSIG = 1
"""Linux's ``prctl`` option: the signal a process gets when its parent thread ends."""


def limit(memory_mb: int, cpu_seconds: int) -> None:
    """Set this process's address-space and CPU-time ceilings (0 leaves one as it is)."""
    if memory_mb > 0:
        ceiling = memory_mb << 20
        resource.setrlimit(resource.RLIMIT_AS, (ceiling, ceiling))
    if cpu_seconds > 0:
        resource.setrlimit(resource.RLIMIT_CPU, (cpu_seconds, cpu_seconds + 5))


def die_with_parent(parent: int) -> None:
    """Be killed when the thread that started this process ends (Linux; elsewhere nothing happens). `parent` is
    the parent's pid as the starter knew it: if it is already gone, end now."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:
        os._exit(1)


def main(argv: list[str]) -> int:
    """Parse ``MB SECONDS -- ARGS…``, set the ceilings and run `mgc ARGS…`."""
    memory, seconds, separator, *rest = argv
    if separator != "--":
        raise SystemExit("usage: python -m mgc.batch.limited MB SECONDS -- ARGS…")
    limit(int(memory), int(seconds))
    parent = os.environ.get("MGC_BATCH_PARENT")
    if parent and parent.isdigit():
        die_with_parent(int(parent))
    from mgc.cli import main as mgc_main

    return mgc_main(rest)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
