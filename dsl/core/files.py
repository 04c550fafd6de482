"""Writing files so that nothing is lost: a failed run never leaves half a file or clobbers an old one."""
from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO, Iterator


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_open(path: str | os.PathLike) -> Iterator[BinaryIO]:
    """A binary file that appears at `path` only when the ``with`` body finishes without an exception.

    It is written as a temporary file in the same folder, synced, given the permissions an ordinary
    ``open(path, "w")`` would give (0666 less the umask, not mkstemp's 0600), then renamed over `path`.
    On an exception the temporary file is removed and an earlier file at `path` is left as it was.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def atomic_write(path: str | os.PathLike, data: str | bytes) -> None:
    """Write `data` (text is UTF-8) to `path` atomically; see `atomic_open`."""
    with atomic_open(path) as fh:
        fh.write(data if isinstance(data, bytes) else data.encode("utf-8"))
