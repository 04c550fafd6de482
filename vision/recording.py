"""The RGBD recording file: a versioned, compressed `.npz` with a JSON header, read without pickle.

Members (docs/recordings.md): ``header.npy`` (uint8, UTF-8 JSON), ``truth.npy`` (uint8, UTF-8 JSON, optional:
per-frame ground truth of synthetic recordings) and per frame ``depth_NNNNNN.npy`` (uint16 (H, W),
millimetres, 0 = no depth), ``rgb_NNNNNN.npy`` (uint8 (H, W, 3)) and, for synthetic recordings,
``mask_NNNNNN.npy`` (uint8 (H, W) instance ids). One member per frame keeps memory flat and lets a damaged
file be reported with the frame it damages. Files are written to a temporary name and renamed.
"""
from __future__ import annotations

import json
import os
import zipfile
import zlib
from dataclasses import dataclass
from typing import Iterable, Iterator

import numpy as np

from dsl.core import atomic_open
from dsl.core import MgError, Span

FORMAT = "mgc-rgbd"
VERSION = 1
E_RECORDING = "E810"
"""A recording that cannot be read: missing, truncated, corrupt, or not of this format."""

_BAD = (zipfile.BadZipFile, zlib.error, ValueError, EOFError, OSError, KeyError, RuntimeError)


def _fail(path: str, message: str) -> MgError:
    return MgError(message, Span.unknown(str(path)), code=E_RECORDING)


def _json_array(value) -> np.ndarray:
    return np.frombuffer(json.dumps(value, ensure_ascii=False).encode("utf-8"), dtype=np.uint8)


def write_recording(path: str | os.PathLike, header: dict,
                    frames: Iterable[tuple[np.ndarray, np.ndarray, np.ndarray | None]],
                    truth: list | None = None, compresslevel: int = 1) -> None:
    """Write a recording atomically: `frames` yields (depth uint16, rgb uint8, mask uint8 or None)."""
    head = dict(header, format=FORMAT, version=VERSION)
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
        if count != head.get("frames"):
            raise ValueError(f"header says {head.get('frames')} frames, {count} were written")


@dataclass
class Recording:
    """An open recording: the header, and frames read one at a time. Use as a context manager."""

    path: str
    header: dict
    _npz: object

    @property
    def frames(self) -> int:
        return int(self.header["frames"])

    @property
    def shape(self) -> tuple[int, int]:
        return int(self.header["height"]), int(self.header["width"])

    def _array(self, name: str, frame: int | None = None) -> np.ndarray:
        where = f" (frame {frame})" if frame is not None else ""
        try:
            return self._npz[name]
        except KeyError:
            raise _fail(self.path, f"recording lacks member {name}.npy{where}") from None
        except _BAD as exc:
            if "allow_pickle" in str(exc):
                raise _fail(self.path, f"member {name}.npy{where} holds pickled Python objects, which are "
                                       "never read") from None
            raise _fail(self.path, f"member {name}.npy{where} is corrupt: {exc}") from None

    def frame(self, i: int) -> tuple[np.ndarray, np.ndarray]:
        """Frame `i` as (depth uint16 (H, W) mm, rgb uint8 (H, W, 3)), checked against the header."""
        if not 0 <= i < self.frames:
            raise IndexError(i)
        depth = self._array(f"depth_{i:06d}", i)
        rgb = self._array(f"rgb_{i:06d}", i)
        h, w = self.shape
        if depth.shape != (h, w) or depth.dtype != np.uint16:
            raise _fail(self.path, f"frame {i}: depth is {depth.dtype}{depth.shape}, expected uint16({h}, {w})")
        if rgb.shape != (h, w, 3) or rgb.dtype != np.uint8:
            raise _fail(self.path, f"frame {i}: rgb is {rgb.dtype}{rgb.shape}, expected uint8({h}, {w}, 3)")
        return depth, rgb

    def __iter__(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        for i in range(self.frames):
            yield self.frame(i)

    def mask(self, i: int) -> np.ndarray:
        """The ground-truth instance mask of a synthetic frame (0 table, i+1 object i, 255 hand)."""
        return self._array(f"mask_{i:06d}", i)

    def truth(self) -> list:
        """Per-frame ground truth of a synthetic recording (see docs/recordings.md)."""
        raw = self._array("truth")
        try:
            return json.loads(bytes(raw).decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise _fail(self.path, f"member truth.npy is not JSON: {exc}") from None

    def close(self) -> None:
        self._npz.close()

    def __enter__(self) -> "Recording":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


_REQUIRED = {"frames": int, "width": int, "height": int, "intrinsics": dict}


def open_recording(path: str | os.PathLike) -> Recording:
    """Open and check a recording; anything wrong is an `MgError` (E810) naming the file and the member."""
    path = str(path)
    try:
        npz = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise _fail(path, "recording not found") from None
    except _BAD as exc:
        raise _fail(path, f"not a readable recording (truncated or not an .npz file): {exc}") from None
    if not hasattr(npz, "files"):
        raise _fail(path, "not a recording: a single .npy array instead of an .npz archive")
    rec = Recording(path, {}, npz)
    try:
        raw = rec._array("header")
        try:
            header = json.loads(bytes(raw).decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise _fail(path, f"header is not JSON: {exc}") from None
        if not isinstance(header, dict) or header.get("format") != FORMAT:
            raise _fail(path, f"not an {FORMAT} recording (header format {header.get('format')!r})"
                        if isinstance(header, dict) else "header is not a JSON object")
        version = header.get("version")
        if not isinstance(version, int) or version > VERSION:
            raise _fail(path, f"recording format version {version!r} is newer than this mgc reads ({VERSION})")
        for key, kind in _REQUIRED.items():
            if not isinstance(header.get(key), kind):
                raise _fail(path, f"header field {key!r} is missing or not a {kind.__name__}")
        for key in ("fx", "fy", "cx", "cy"):
            if not isinstance(header["intrinsics"].get(key), (int, float)):
                raise _fail(path, f"header field intrinsics.{key} is missing or not a number")
        present = {f[:-4] if f.endswith(".npy") else f for f in npz.files}
        for i in (0, header["frames"] - 1):
            for name in (f"depth_{i:06d}", f"rgb_{i:06d}"):
                if header["frames"] > 0 and name not in present:
                    raise _fail(path, f"recording lacks member {name}.npy (frame {i}); truncated?")
    except MgError:
        npz.close()
        raise
    rec.header = header
    return rec
