"""dsl.core.files: a failed write never clobbers an earlier result, and files get ordinary permissions."""
import os
import stat

import pytest

from dsl.core.files import atomic_open, atomic_write


def test_atomic_write_replaces_with_ordinary_permissions(tmp_path):
    target = tmp_path / "sub" / "out.json"
    atomic_write(target, "first →\n")
    atomic_write(target, b"second")
    assert target.read_bytes() == b"second"
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~mask
    assert [p.name for p in target.parent.iterdir()] == ["out.json"]  # no temporary file left behind


def test_a_failed_write_leaves_the_earlier_file_untouched(tmp_path):
    target = tmp_path / "result.npz"
    atomic_write(target, b"earlier result")
    with pytest.raises(RuntimeError):
        with atomic_open(target) as fh:
            fh.write(b"half of a new")
            raise RuntimeError("the run failed half-way")
    assert target.read_bytes() == b"earlier result"
    assert [p.name for p in tmp_path.iterdir()] == ["result.npz"]


# ----------------------------------------------------------------------------------------------- the one policy
# Temporary folders, links, FIFOs and sockets made here, and simulated OS errors: never a real system path.

import errno
import socket

from dsl.core import MgError


def _code(exc_info) -> str:
    return exc_info.value.diagnostics[0].code


def test_a_symlink_is_followed_and_its_target_replaced_in_its_own_folder(tmp_path):
    real_dir = tmp_path / "real"
    real_dir.mkdir()
    target = real_dir / "plan.json"
    target.write_text("old")
    target.chmod(0o640)
    links = tmp_path / "links"
    links.mkdir()
    (links / "first").symlink_to(target)
    (links / "plan.json").symlink_to(links / "first")  # a chain of two links
    atomic_write(links / "plan.json", "new")
    assert (links / "plan.json").is_symlink() and (links / "first").is_symlink()
    assert target.read_text() == "new"
    assert stat.S_IMODE(target.stat().st_mode) == 0o640  # permission bits kept
    assert sorted(p.name for p in links.iterdir()) == ["first", "plan.json"]  # no temporary file beside the link
    assert [p.name for p in real_dir.iterdir()] == ["plan.json"]


def test_a_dangling_symlink_creates_its_target(tmp_path):
    (tmp_path / "out.json").symlink_to(tmp_path / "made" / "out.json")
    atomic_write(tmp_path / "out.json", "x")
    assert (tmp_path / "made" / "out.json").read_text() == "x" and (tmp_path / "out.json").is_symlink()


@pytest.mark.parametrize("kind", ["folder", "fifo", "socket", "link to folder", "link to fifo"])
def test_a_target_that_is_not_a_regular_file_is_refused_and_left_alone(tmp_path, kind):
    node = tmp_path / "node"
    if "folder" in kind:
        node.mkdir()
    elif "fifo" in kind:
        os.mkfifo(node)
    else:
        server = socket.socket(socket.AF_UNIX)
        server.bind(str(node))
    path = tmp_path / "link" if kind.startswith("link") else node
    if kind.startswith("link"):
        path.symlink_to(node)
    before = os.lstat(node)
    with pytest.raises(MgError) as caught:
        atomic_write(path, "data")
    d = caught.value.diagnostics[0]
    assert d.code == "E011" and d.span.file == str(path) and "not a regular file" in d.message
    after = os.lstat(node)
    assert (after.st_ino, after.st_mode) == (before.st_ino, before.st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted({"node", path.name})


def test_a_character_device_is_refused(tmp_path, monkeypatch):
    """A device node (as /dev/full, which an earlier writer replaced when run as root) — simulated by its mode."""
    path = tmp_path / "full"
    path.write_text("")
    real_stat = os.stat

    def as_device(p, *a, **k):
        info = real_stat(p, *a, **k)
        if str(p) == str(path):
            return os.stat_result((stat.S_IFCHR | 0o666,) + tuple(info)[1:])
        return info
    monkeypatch.setattr(os, "stat", as_device)
    with pytest.raises(MgError) as caught:
        atomic_write(path, "data")
    assert _code(caught) == "E011" and "character device" in caught.value.diagnostics[0].message


@pytest.mark.parametrize("number, words", [(errno.EACCES, "permission denied"), (errno.EBUSY, "busy"),
                                           (errno.ENOSPC, "no space left"), (errno.ENAMETOOLONG, "too long"),
                                           (errno.EROFS, "read-only")])
@pytest.mark.parametrize("stage", ["mkstemp", "write", "replace"])
def test_os_errors_become_located_diagnostics_and_nothing_is_left(tmp_path, monkeypatch, number, words, stage):
    import tempfile

    target = tmp_path / "out.json"
    target.write_text("earlier")
    failure = OSError(number, os.strerror(number))
    if stage == "mkstemp":
        monkeypatch.setattr(tempfile, "mkstemp", lambda *a, **k: (_ for _ in ()).throw(failure))
    elif stage == "replace":
        monkeypatch.setattr(os, "replace", lambda *a, **k: (_ for _ in ()).throw(failure))
    with pytest.raises(MgError) as caught:
        if stage == "write":
            with atomic_open(target):
                raise failure
        else:
            atomic_write(target, "new")
    d = caught.value.diagnostics[0]
    assert d.code == "E011" and d.span.file == str(target) and words in d.message
    assert target.read_text() == "earlier" and [p.name for p in tmp_path.iterdir()] == ["out.json"]


def test_an_error_about_another_file_inside_the_body_is_not_blamed_on_the_output(tmp_path):
    with pytest.raises(FileNotFoundError):
        with atomic_open(tmp_path / "out.bin"):
            open(tmp_path / "missing-input")
    assert list(tmp_path.iterdir()) == []


def test_a_path_through_a_file_and_a_long_name_are_located_errors(tmp_path):
    (tmp_path / "file").write_text("")
    for path in (tmp_path / "file" / "out.json", tmp_path / ("n" * 300 + ".json")):
        with pytest.raises(MgError) as caught:
            atomic_write(path, "x")
        assert _code(caught) == "E011"
    assert [p.name for p in tmp_path.iterdir()] == ["file"]


def test_ensure_folder(tmp_path):
    from dsl.core import ensure_folder

    assert ensure_folder(tmp_path / "a" / "b").is_dir()
    (tmp_path / "f").write_text("")
    with pytest.raises(MgError) as caught:
        ensure_folder(tmp_path / "f")
    assert _code(caught) == "E011"
