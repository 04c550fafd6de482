"""The RGBD recording file: a versioned, compressed `.npz` with a JSON header, read without pickle.

Members (docs/recordings.md): ``header.npy`` (uint8, UTF-8 JSON), ``truth.npy`` (uint8, UTF-8 JSON, optional:
per-frame ground truth of synthetic recordings), ``stamps.npy`` (float64 (frames,), seconds from the first
frame; version 2, optional) and per frame ``depth_NNNNNN.npy`` (uint16 (H, W), millimetres, 0 = no depth),
``rgb_NNNNNN.npy`` (uint8 (H, W, 3)) and, for synthetic recordings, ``mask_NNNNNN.npy`` (uint8 (H, W)
instance ids). One member per frame keeps memory flat and lets a damaged file be reported with the frame it
damages. Files are written to a temporary name and renamed.

Nothing is allocated from what a file claims before it is checked: the header's intrinsics and sizes are
validated (E817), and every member's ``.npy`` header (dtype and shape) and its stored size are compared with
what the recording header implies before its data is read (E818).
"""
from __future__ import annotations

import json
import math
import os
import zipfile
import zlib
from dataclasses import dataclass
from typing import Iterable, Iterator

import numpy as np

from dsl.core import atomic_open
from dsl.core import MgError, Span

FORMAT = "mgc-rgbd"
VERSION = 2
"""Version 2 adds the optional ``stamps.npy`` member and the ``source`` header field; version 1 files load."""
E_RECORDING = "E810"
"""A recording that cannot be read: missing, truncated, corrupt, or not of this format."""
E_INTRINSICS = "E817"
"""A recording header whose intrinsics or image size are not usable (fx ≤ 0, not finite, absurd sizes)."""
E_MEMBER = "E818"
"""A member whose stored array is not the dtype and shape the header implies, or too large to be one."""

MAX_SIDE = 8192
"""Largest image width or height accepted (pixels): larger claims are corrupt headers, not cameras."""
MAX_FRAMES = 10_000_000
"""Largest frame count accepted (over three days at 30 fps)."""
MAX_JSON_MEMBER = 1 << 28
"""Largest header or truth member (bytes, 256 MiB)."""

_BAD = (zipfile.BadZipFile, zlib.error, ValueError, EOFError, OSError, KeyError, RuntimeError)


def _fail(path: str, message: str) -> MgError:
    return MgError(message, Span.unknown(str(path)), code=E_RECORDING)


def _json_array(value) -> np.ndarray:
    return np.frombuffer(json.dumps(value, ensure_ascii=False).encode("utf-8"), dtype=np.uint8)


def write_recording(path: str | os.PathLike, header: dict,
                    frames: Iterable[tuple[np.ndarray, np.ndarray, np.ndarray | None]],
                    truth: list | None = None, compresslevel: int = 1,
                    stamps: Iterable[float] | None = None) -> None:
    """Write a recording atomically: `frames` yields (depth uint16, rgb uint8, mask uint8 or None); `stamps`
    (seconds from the first frame, one per frame) becomes ``stamps.npy``."""
    head = dict(header, format=FORMAT, version=VERSION)
    check_header(os.fspath(path), head)
    with atomic_open(path) as fh:
        with zipfile.ZipFile(fh, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=compresslevel,
                             allowZip64=True) as zf:
            def put(name: str, array: np.ndarray) -> None:
                with zf.open(name + ".npy", "w", force_zip64=True) as member:
                    np.lib.format.write_array(member, np.ascontiguousarray(array), allow_pickle=False)

            put("header", _json_array(head))
            count = 0
            for i, (depth, rgb, mask) in enumerate(frames):
                put(f"depth_{i:06d}", depth)
                put(f"rgb_{i:06d}", rgb)
                if mask is not None:
                    put(f"mask_{i:06d}", mask)
                count += 1
            if truth is not None:
                put("truth", _json_array(truth))
            if stamps is not None:
                times = np.asarray(list(stamps), np.float64)
                if times.shape != (count,):
                    raise ValueError(f"{times.size} timestamps for {count} frames")
                put("stamps", times)
        if count != head.get("frames"):
            raise ValueError(f"header says {head.get('frames')} frames, {count} were written")


def _read_member(zf: zipfile.ZipFile, name: str, dtype: np.dtype, shape: tuple | None,
                 limit: int) -> np.ndarray:
    """The array in member `name` after its ``.npy`` header was checked: `dtype`, `shape` (None: any 1-D
    shape of at most `limit` bytes) and the stored size; ValueError (with the reason) otherwise."""
    info = zf.getinfo(name + ".npy")
    expected = None if shape is None else int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
    if info.file_size > (limit if expected is None else expected + 4096):
        raise _SizeError(f"holds {info.file_size} bytes, more than the "
                         f"{limit if expected is None else expected} its frame can have")
    with zf.open(info) as fh:
        version = np.lib.format.read_magic(fh)
        if version == (1, 0):
            found, fortran, kind = np.lib.format.read_array_header_1_0(fh)
        elif version in ((2, 0), (3, 0)):
            found, fortran, kind = np.lib.format.read_array_header_2_0(fh)
        else:
            raise ValueError(f"unknown .npy version {version}")
        if kind.hasobject:
            raise _PickleError()
        if kind.newbyteorder("=") != dtype.newbyteorder("=") and kind != dtype:
            raise _SizeError(f"is {kind}{tuple(found)}, expected {dtype}"
                             f"{'' if shape is None else tuple(shape)}")
        if shape is None:
            if len(found) != 1:
                raise _SizeError(f"has shape {tuple(found)}, expected one dimension")
        elif tuple(found) != tuple(shape):
            raise _SizeError(f"is {kind}{tuple(found)}, expected {dtype}{tuple(shape)}")
        count = int(np.prod(found, dtype=np.int64))
        nbytes = count * kind.itemsize
        if nbytes > (limit if expected is None else expected):
            raise _SizeError(f"claims {nbytes} bytes, more than the limit")
        data = fh.read(nbytes)
        if len(data) != nbytes:
            raise ValueError(f"ends after {len(data)} of {nbytes} bytes")
    array = np.frombuffer(data, dtype=kind, count=count)
    array = array.reshape(found, order="F" if fortran else "C")
    if kind != dtype:
        array = array.astype(dtype)
    return array


class _SizeError(ValueError):
    """A member whose header disagrees with the recording's (E818)."""


class _PickleError(ValueError):
    """A member holding Python objects."""


@dataclass
class Recording:
    """An open recording: the header, and frames read one at a time. Use as a context manager."""

    path: str
    header: dict
    _zip: zipfile.ZipFile

    @property
    def frames(self) -> int:
        return int(self.header["frames"])

    @property
    def shape(self) -> tuple[int, int]:
        return int(self.header["height"]), int(self.header["width"])

    def _array(self, name: str, frame: int | None = None, dtype=np.uint8, shape: tuple | None = None,
               limit: int = MAX_JSON_MEMBER) -> np.ndarray:
        where = f" (frame {frame})" if frame is not None else ""
        try:
            return _read_member(self._zip, name, np.dtype(dtype), shape, limit)
        except KeyError:
            raise _fail(self.path, f"recording lacks member {name}.npy{where}") from None
        except _PickleError:
            raise _fail(self.path, f"member {name}.npy{where} holds pickled Python objects, which are "
                                   "never read") from None
        except _SizeError as exc:
            raise MgError(f"member {name}.npy{where} {exc}", Span.unknown(self.path), code=E_MEMBER) from None
        except MemoryError:
            raise MgError(f"member {name}.npy{where} does not fit in memory", Span.unknown(self.path),
                          code=E_MEMBER) from None
        except _BAD as exc:
            raise _fail(self.path, f"member {name}.npy{where} is corrupt: {exc}") from None

    def frame(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Frame `i` as (depth uint16 (H, W) mm, rgb uint8 (H, W, 3)), checked against the header."""
        if not 0 <= i < self.frames:
            raise IndexError(i)
        h, w = self.shape
        depth = self._array(f"depth_{i:06d}", i, np.uint16, (h, w))
        rgb = self._array(f"rgb_{i:06d}", i, np.uint8, (h, w, 3))
        return depth, rgb

    def __iter__(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        for i in range(self.frames):
            yield self.frame(i)

    def mask(self, i: int) -> np.ndarray:
        """The ground-truth instance mask of a synthetic frame (0 table, i+1 object i, 255 hand)."""
        return self._array(f"mask_{i:06d}", i, np.uint8, self.shape)

    def stamps(self) -> np.ndarray:
        """Seconds of every frame from the first: ``stamps.npy`` when present (version 2), else frame
        numbers over the header's ``fps`` (30 when absent)."""
        if "stamps.npy" in self._zip.namelist():
            times = self._array("stamps", None, np.float64, (self.frames,))
            if not np.all(np.isfinite(times)):
                raise _fail(self.path, "member stamps.npy holds a timestamp that is not a finite number")
            return times
        fps = self.header.get("fps", 30.0)
        fps = float(fps) if isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0 else 30.0
        return np.arange(self.frames, dtype=np.float64) / fps

    def truth(self) -> list:
        """Per-frame ground truth of a synthetic recording (see docs/recordings.md)."""
        raw = self._array("truth")
        try:
            return json.loads(bytes(raw).decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
            raise _fail(self.path, f"member truth.npy is not JSON: {exc}") from None

    def close(self) -> None:
        self._zip.close()

    def __enter__(self) -> "Recording":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


_REQUIRED = {"frames": int, "width": int, "height": int, "intrinsics": dict}


def check_header(path: str, header: dict) -> None:
    """Sizes and intrinsics of a header, before anything is allocated from them (E817, located at `path`).

    Readers call it before they allocate; writers before they write, so that no writer makes a recording its
    reader refuses.

    >>> check_header("cam.json", {"frames": 1, "width": 64, "height": 48,
    ...                           "intrinsics": {"fx": 500, "fy": 500, "cx": 5000, "cy": 24}})
    Traceback (most recent call last):
    dsl.core.diagnostics.MgError: cam.json:1:1: error[E817]: intrinsics.cx is 5000: the principal point lies far outside the 64 × 48 image
    """
    for key, kind in _REQUIRED.items():
        if not isinstance(header.get(key), kind) or isinstance(header.get(key), bool):
            raise _fail(path, f"header field {key!r} is missing or not a {kind.__name__}")

    def bad(message: str) -> MgError:
        return MgError(message, Span.unknown(path), code=E_INTRINSICS)

    if not 0 <= header["frames"] <= MAX_FRAMES:
        raise bad(f"header field 'frames' is {header['frames']}: expected 0 to {MAX_FRAMES}")
    for key in ("width", "height"):
        if not 1 <= header[key] <= MAX_SIDE:
            raise bad(f"header field {key!r} is {header[key]}: expected 1 to {MAX_SIDE} pixels")
    intr = header["intrinsics"]
    for key in ("fx", "fy", "cx", "cy"):
        value = intr.get(key)
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            raise _fail(path, f"header field intrinsics.{key} is missing or not a number")
        if not math.isfinite(value):
            raise bad(f"intrinsics.{key} is {value}: not a finite number")
    for key in ("fx", "fy"):
        if not 1e-3 <= intr[key] <= 1e6:
            raise bad(f"intrinsics.{key} is {intr[key]}: a focal length is a positive number of pixels, "
                      "0.001 to 1e6")
    for key, side in (("cx", header["width"]), ("cy", header["height"])):
        if not -side <= intr[key] <= 2 * side:
            raise bad(f"intrinsics.{key} is {intr[key]}: the principal point lies far outside the "
                      f"{header['width']} × {header['height']} image")


def open_recording(path: str | os.PathLike) -> Recording:
    """Open and check a recording; anything wrong is an `MgError` naming the file and the member (E810 for
    damaged files, E817 for unusable intrinsics or sizes, E818 for members of the wrong size)."""
    path = str(path)
    try:
        zf = zipfile.ZipFile(path)
    except FileNotFoundError:
        raise _fail(path, "recording not found") from None
    except IsADirectoryError:
        raise _fail(path, "is a folder, not a recording (`mgc vision import` converts folders)") from None
    except _BAD as exc:
        raise _fail(path, f"not a readable recording (truncated or not an .npz file): {exc}") from None
    rec = Recording(path, {}, zf)
    try:
        names = set(zf.namelist())
        if "header.npy" not in names:
            raise _fail(path, "not a recording: the archive has no header.npy member")
        raw = rec._array("header")
        try:
            header = json.loads(bytes(raw).decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
            raise _fail(path, f"header is not JSON: {exc}") from None
        if not isinstance(header, dict) or header.get("format") != FORMAT:
            raise _fail(path, f"not an {FORMAT} recording (header format {header.get('format')!r})"
                        if isinstance(header, dict) else "header is not a JSON object")
        version = header.get("version")
        if not isinstance(version, int) or version > VERSION:
            raise _fail(path, f"recording format version {version!r} is newer than this mgc reads ({VERSION})")
        check_header(path, header)
        for i in (0, header["frames"] - 1):
            for name in (f"depth_{i:06d}", f"rgb_{i:06d}"):
                if header["frames"] > 0 and name + ".npy" not in names:
                    raise _fail(path, f"recording lacks member {name}.npy (frame {i}); truncated?")
    except MgError:
        zf.close()
        raise
    rec.header = header
    return rec
