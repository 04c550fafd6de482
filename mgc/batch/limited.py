"""``python -m mgc.batch.limited MB SECONDS -- ARGS…``: `mgc ARGS…` under an address-space ceiling of MB MiB and a
CPU-time ceiling of SECONDS (0: none), set in the child itself before anything is imported.

The batch runner starts each problem this way rather than with ``preexec_fn``, which is unsafe in a process
with threads (a Dask worker has several). The ceilings are a safety net under the planner's own limits
(``--max-memory``, E306; ``--timeout``, E307): a problem that passes them dies alone, and its result says so.
"""
from __future__ import annotations

import resource
import sys


def limit(memory_mb: int, cpu_seconds: int) -> None:
    """Set this process's address-space and CPU-time ceilings (0 leaves one as it is)."""
    if memory_mb > 0:
        ceiling = memory_mb << 20
        resource.setrlimit(resource.RLIMIT_AS, (ceiling, ceiling))
    if cpu_seconds > 0:
        resource.setrlimit(resource.RLIMIT_CPU, (cpu_seconds, cpu_seconds + 5))


def main(argv: list[str]) -> int:
    """Parse ``MB SECONDS -- ARGS…``, set the ceilings and run `mgc ARGS…`."""
    memory, seconds, separator, *rest = argv
    if separator != "--":
        raise SystemExit("usage: python -m mgc.batch.limited MB SECONDS -- ARGS…")
    limit(int(memory), int(seconds))
    from mgc.cli import main as mgc_main

    return mgc_main(rest)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
