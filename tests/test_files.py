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
