"""Writing files so that nothing is lost: one writer, one policy, for every output of the project.

The policy (docs/cli.md, "Files"):

- An output appears only when it is complete: it is written as a temporary file in the folder of its final
  target, synced, then renamed over the target. A failed run leaves an earlier file as it was.
- An output path that is a symbolic link (or a chain of them) is followed, and the link's *target* is replaced
  atomically in the target's own folder; the link itself stays a link. A dangling link creates its target.
- A path whose final target exists and is not a regular file — a folder, a device, a FIFO, a socket — is
  refused, never replaced (`E011`).
- A replaced file keeps its permission bits; a new file gets those an ordinary ``open(path, "w")`` gives
  (0666 less the umask, not mkstemp's 0600).
- Every operating-system error (permission denied, a busy or read-only file system, a full disk, a name
  too long, …) becomes an `MgError` (`E011`) that names the path and says what to do, never a traceback.

    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> atomic_write(folder / "plan.json", "{}\\n")
    >>> (folder / "plan.json").read_text()
    '{}\\n'
    >>> try:
    ...     atomic_write(folder, "x")
    ... except MgError as exc:
    ...     print(exc.diagnostics[0].code, "is a folder" in exc.diagnostics[0].message)
    E011 True
"""
from __future__ import annotations

import errno
import os
import stat
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO, Iterator, NamedTuple

from dsl.core.diagnostics import MgError, Span, error

E_OUTPUT = "E011"
"""The code of every refused or failed output (documented in docs/cli.md)."""

_KIND = ((stat.S_ISDIR, "a folder"), (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
         (stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISSOCK, "a socket"))

_ADVICE = {
    errno.EACCES: "permission denied: choose a folder you can write to",
    errno.EPERM: "operation not permitted: choose a folder you can write to",
    errno.EROFS: "the file system is read-only: choose another folder",
    errno.ENOSPC: "no space left on the device: free some space or write elsewhere",
    errno.EDQUOT: "the disk quota is exhausted: free some space or write elsewhere",
    errno.EBUSY: "the path is busy (a mount point or a file in use): choose another path",
    errno.ENAMETOOLONG: "the file name is too long for the file system: choose a shorter name",
    errno.ELOOP: "the path has a loop of symbolic links",
    errno.ENOTDIR: "a part of the path is a file, not a folder",
    errno.EISDIR: "the path is a folder: give a file name",
    errno.EEXIST: "a part of the path exists and is not a folder",
    errno.EXDEV: "the temporary file and the target are on different file systems",
}


class OutputTarget(NamedTuple):
    """Where an output really goes: the final target of `path` (symbolic links followed) and the permission
    bits to give the new file."""

    path: Path
    mode: int


def output_error(path: str | os.PathLike, message: str) -> MgError:
    """The `MgError` (E011) for an output at `path` that cannot be written, located at the path itself."""
    return MgError(error(E_OUTPUT, f"cannot write {os.fspath(path)}: {message}", Span.unknown(os.fspath(path))))


def os_error_text(exc: OSError) -> str:
    """What an operating-system error means for the user: its advice, or its own text."""
    advice = _ADVICE.get(exc.errno) if exc.errno is not None else None
    return advice or exc.strerror or type(exc).__name__


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def output_target(path: str | os.PathLike) -> OutputTarget:
    """The file an output at `path` replaces, after the policy of the module docstring; E011 when refused.

    The folders leading to a new target are created.
    """
    shown = os.fspath(path)
    if not shown:
        raise output_error("''", "an empty path")
    try:
        target = Path(os.path.realpath(shown))
        try:
            info = os.stat(target)
        except FileNotFoundError:
            target.parent.mkdir(parents=True, exist_ok=True)
            return OutputTarget(target, 0o666 & ~_umask())
        for test, kind in _KIND:
            if test(info.st_mode):
                via = "" if target == Path(os.path.abspath(shown)) else f" (the link leads to {target})"
                hint = "give a file name" if kind == "a folder" else "write to a regular file"
                raise output_error(shown, f"it is {kind}{via}, not a regular file, and is left alone; {hint}")
        return OutputTarget(target, stat.S_IMODE(info.st_mode))
    except OSError as exc:
        raise output_error(shown, os_error_text(exc)) from None


def ensure_folder(path: str | os.PathLike) -> Path:
    """Create the output folder `path` (and its parents) unless it is one already; E011 when it cannot be, or
    when it exists and is not a folder. Returns the path as given."""
    folder = Path(path)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise output_error(folder, "it exists and is not a folder") from None
    except OSError as exc:
        raise output_error(folder, os_error_text(exc)) from None
    return folder


@contextmanager
def atomic_open(path: str | os.PathLike) -> Iterator[BinaryIO]:
    """A binary file that appears at `path` (its final target) only when the ``with`` body finishes without an
    exception; the policy is the module's. On an exception the temporary file is removed and an earlier file
    is left as it was. Operating-system errors of writing become `MgError` (E011)."""
    shown = os.fspath(path)
    target, mode = output_target(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name[:200]}.", suffix=".tmp", dir=target.parent)
    except OSError as exc:
        raise output_error(shown, os_error_text(exc)) from None
    try:
        try:
            with os.fdopen(fd, "wb") as fh:
                yield fh
                fh.flush()
                os.fsync(fh.fileno())
            os.chmod(tmp, mode)
            os.replace(tmp, target)
        except OSError as exc:
            if exc.filename not in (None, tmp, str(target)):
                raise  # the body's own business with another file
            raise output_error(shown, os_error_text(exc)) from None
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def atomic_write(path: str | os.PathLike, data: str | bytes) -> None:
    """Write `data` (text is UTF-8) to `path` atomically, after the policy of the module docstring."""
    with atomic_open(path) as fh:
        fh.write(data if isinstance(data, bytes) else data.encode("utf-8"))
