"""Real RGBD recordings in: TUM RGB-D folders, folders of PNG pairs, ROS 1 and ROS 2 bags → the recording format.

`import_recording(source, output)` recognises the source by its shape:

* a **TUM RGB-D folder** (`rgb.txt` and `depth.txt` listing ``timestamp filename`` lines, `rgb/` colour PNGs,
  `depth/` 16-bit PNGs, depth scale 5000 per metre): colour and depth are associated by nearest timestamp
  (within `MAX_ASSOCIATION`, as the benchmark's ``associate.py``);
* a **folder of PNG pairs** with a camera JSON: `rgb/` (or `color/`, `colour/`) and `depth/` holding files of
  the same names, or ``NAME_rgb.png``/``NAME_color.png`` beside ``NAME_depth.png``; frames in natural name
  order at the JSON's ``fps`` (default 30), depth scale 1000 per metre (millimetres) unless the JSON says;
* a **ROS 1 bag** (``.bag``) or a **ROS 2 bag** (its folder, or its ``.db3``/``.mcap`` file), read with the
  `rosbags` library: `sensor_msgs/Image` (or `CompressedImage`) colour and depth topics and a `CameraInfo`
  topic, picked automatically or named with `topics`; depth in ``16UC1`` millimetres or ``32FC1`` metres.

Intrinsics come from `intrinsics`, else ``camera.json`` (``{"fx", "fy", "cx", "cy"}``, optional
``"depth_scale"`` and ``"fps"``) beside the images, else (bags) the `CameraInfo` topic. Colour and depth must be
registered (the same pixel grid): a size mismatch is refused with the topics to use instead. Errors are
`MgError` E819 naming the source (and the line of a TUM list).
"""
from __future__ import annotations

import io
import json
import math
import os
import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator, NamedTuple

import cv2
import numpy as np
from PIL import Image, UnidentifiedImageError

from dsl.core import MgError, Span

from vision.camera import Intrinsics
from vision.recording import MAX_SIDE, check_header, write_recording

E_IMPORT = "E819"
"""A source `mgc vision import` cannot convert: unknown layout, unreadable image, unregistered streams."""

MAX_ASSOCIATION = 0.02
"""Largest time (s) between a depth image and the colour image paired with it (TUM's associate.py default)."""
TUM_DEPTH_SCALE = 5000.0
"""Depth units per metre of TUM RGB-D's 16-bit PNGs."""
PNG_DEPTH_SCALE = 1000.0
"""Depth units per metre of a PNG pair folder unless its camera JSON says (millimetres: OpenNI, RealSense)."""
COLOUR_DIRS = ("rgb", "color", "colour")


class Frame(NamedTuple):
    stamp: float
    depth_mm: np.ndarray     # uint16 (H, W)
    rgb: np.ndarray          # uint8 (H, W, 3)


@dataclass(frozen=True)
class ImportSummary:
    """What was converted: the source's kind, frames written, the intrinsics used and pairs dropped."""

    path: str
    source: str
    kind: str
    frames: int
    width: int
    height: int
    intrinsics: dict
    dropped: int
    duration: float
    topics: tuple[str, ...] = ()

    def to_json(self) -> dict:
        return {"path": self.path, "source": self.source, "kind": self.kind, "frames": self.frames,
                "width": self.width, "height": self.height, "intrinsics": self.intrinsics,
                "dropped": self.dropped, "duration": round(self.duration, 6), "topics": list(self.topics)}


def _fail(where: str | os.PathLike, message: str, line: int = 1) -> MgError:
    return MgError(message, Span(str(where), line, 1, line, 1), code=E_IMPORT)


# ----------------------------------------------------------------------------------------------- images


def depth_to_mm(depth: np.ndarray, per_metre: float) -> np.ndarray:
    """Depth in units of 1/`per_metre` m (integers) or metres (floats, NaN for none) → uint16 millimetres."""
    if depth.dtype.kind == "f":
        mm = np.nan_to_num(depth.astype(np.float64) * 1000.0, nan=0.0, posinf=0.0, neginf=0.0)
    else:
        mm = depth.astype(np.float64) * (1000.0 / per_metre)
    return np.clip(np.rint(mm), 0, 65535).astype(np.uint16)


def _check_encoded_size(source: Path | bytes, where) -> None:
    """Refuse an encoded image whose header claims more than `MAX_SIDE` pixels a side *before* it is decoded
    (a corrupt or hostile PNG/JPEG header would make the decoder allocate what it claims). Only the header is
    read (Pillow opens lazily); a format Pillow does not know is left to the decoder to refuse."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            with Image.open(io.BytesIO(source) if isinstance(source, bytes) else source) as image:
                w, h = image.size
    except Image.DecompressionBombError:
        raise _fail(where, f"its header claims an image of more than {MAX_SIDE}×{MAX_SIDE} pixels: a corrupt "
                           "image") from None
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError):
        return
    if not (0 < w <= MAX_SIDE and 0 < h <= MAX_SIDE):
        raise _fail(where, f"its header claims {w}×{h} pixels (at most {MAX_SIDE} a side): a corrupt image")


def _read_png(path: Path, depth: bool) -> np.ndarray:
    if not path.is_file():
        raise _fail(path, "no such image file" if not path.exists() else "not a regular file")
    _check_encoded_size(path, path)
    image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise _fail(path, "cannot read this image (not PNG/JPEG, or damaged)")
    if depth:
        if image.ndim != 2 or image.dtype not in (np.uint16, np.float32):
            raise _fail(path, f"a depth image is one 16-bit channel; this one is {image.dtype} with "
                              f"{1 if image.ndim == 2 else image.shape[2]} channels")
        return image
    if image.dtype != np.uint8:
        image = (image / 257).astype(np.uint8) if image.dtype == np.uint16 else image.astype(np.uint8)
    if image.ndim == 2:
        return cv2.cvtColor(image, cv2.COLOR_GRAY2RGB)
    if image.shape[2] == 4:
        return cv2.cvtColor(image, cv2.COLOR_BGRA2RGB)
    return cv2.cvtColor(image, cv2.COLOR_BGR2RGB)


def _check_sizes(where, depth: np.ndarray, rgb: np.ndarray, hint: str) -> None:
    if depth.shape[:2] != rgb.shape[:2]:
        raise _fail(where, f"colour is {rgb.shape[1]}×{rgb.shape[0]} and depth {depth.shape[1]}×{depth.shape[0]}: "
                           f"the streams are not registered to one pixel grid; {hint}")
    if max(depth.shape[:2]) > MAX_SIDE:
        raise _fail(where, f"images of {depth.shape[1]}×{depth.shape[0]} pixels are larger than {MAX_SIDE}")


def _natural(name: str) -> list:
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", name)]


def associate(depth_stamps: list[float], colour_stamps: list[float], max_dt: float = MAX_ASSOCIATION
              ) -> list[tuple[int, int]]:
    """Pairs (depth index, colour index) of nearest timestamps, each image used once, greedily by the
    smallest difference as TUM's associate.py; pairs further apart than `max_dt` are dropped.

    >>> associate([0.0, 0.033, 0.066], [0.001, 0.035, 0.2])
    [(0, 0), (1, 1)]
    """
    if not depth_stamps or not colour_stamps:
        return []
    colour = np.asarray(colour_stamps)
    order = np.argsort(colour)
    candidates = []
    for i, t in enumerate(depth_stamps):
        k = int(np.searchsorted(colour[order], t))
        for j in (k - 2, k - 1, k, k + 1):
            if 0 <= j < len(order):
                c = int(order[j])
                dt = abs(colour[c] - t)
                if dt <= max_dt:
                    candidates.append((dt, i, c))
    candidates.sort()
    used_d, used_c, pairs = set(), set(), []
    for _, i, c in candidates:
        if i not in used_d and c not in used_c:
            used_d.add(i)
            used_c.add(c)
            pairs.append((i, c))
    return sorted(pairs)


# ----------------------------------------------------------------------------------------------- camera JSON


def parse_intrinsics(text: str) -> tuple[float, float, float, float]:
    """``"FX,FY,CX,CY"`` → four finite numbers with positive focal lengths; ValueError otherwise."""
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 4:
        raise ValueError("expected four numbers FX,FY,CX,CY")
    values = tuple(float(p) for p in parts)
    if not all(math.isfinite(v) for v in values) or values[0] <= 0 or values[1] <= 0:
        raise ValueError("focal lengths must be positive and all four numbers finite")
    return values  # type: ignore[return-value]


def _camera_json(folder: Path) -> dict:
    """The folder's camera JSON (``camera.json``, or the only ``*.json`` there), or {}."""
    path = folder / "camera.json"
    if not path.exists():
        found = sorted(folder.glob("*.json"))
        if len(found) != 1:
            return {}
        path = found[0]
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise _fail(path, f"cannot read the camera file: {exc}") from None
    except json.JSONDecodeError as exc:
        raise MgError(f"the camera file is not JSON: {exc.msg}", Span(str(path), exc.lineno, exc.colno,
                                                                      exc.lineno, exc.colno + 1),
                      code=E_IMPORT) from None
    if not isinstance(data, dict):
        raise _fail(path, 'the camera file holds a JSON object {"fx": …, "fy": …, "cx": …, "cy": …}')
    for key in ("fx", "fy", "cx", "cy", "depth_scale", "fps"):
        if key in data and (not isinstance(data[key], (int, float)) or isinstance(data[key], bool)
                            or not math.isfinite(data[key])):
            raise _fail(path, f"camera field {key!r} is not a number")
    for key in ("fx", "fy", "depth_scale", "fps"):
        if key in data and data[key] <= 0:
            raise _fail(path, f"camera field {key!r} must be positive")
    return dict(data, _path=str(path))


def _intrinsics(given, camera: dict, where, width: int, height: int) -> Intrinsics:
    if given is not None:
        fx, fy, cx, cy = given
    elif all(k in camera for k in ("fx", "fy", "cx", "cy")):
        fx, fy, cx, cy = (float(camera[k]) for k in ("fx", "fy", "cx", "cy"))
    else:
        raise _fail(where, "no intrinsics: pass --intrinsics FX,FY,CX,CY or put a camera.json "
                           '{"fx": …, "fy": …, "cx": …, "cy": …} beside the images')
    return Intrinsics(float(fx), float(fy), float(cx), float(cy), width, height)


# ----------------------------------------------------------------------------------------------- TUM and PNG


def _tum_list(path: Path) -> list[tuple[float, str, int]]:
    if not path.exists():
        raise _fail(path, "missing: a TUM RGB-D folder lists its images in rgb.txt and depth.txt")
    out = []
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise _fail(path, f"cannot read: {exc}") from None
    for n, line in enumerate(lines, 1):
        body = line.split("#", 1)[0].strip()
        if not body:
            continue
        fields = body.split()
        try:
            stamp = float(fields[0])
            if not math.isfinite(stamp) or len(fields) < 2:
                raise ValueError
        except ValueError:
            raise _fail(path, f"line {n}: expected 'timestamp filename'", n) from None
        out.append((stamp, fields[1], n))
    return out


def _image_path(folder: Path, name: str, listing: Path, line: int) -> Path:
    path = (folder / name).resolve()
    if folder.resolve() not in path.parents:
        raise _fail(listing, f"line {line}: {name!r} lies outside the folder", line)
    return path


def _tum(folder: Path, given, max_dt: float):
    camera = _camera_json(folder)
    scale = float(camera.get("depth_scale", TUM_DEPTH_SCALE))
    colour = _tum_list(folder / "rgb.txt")
    depth = _tum_list(folder / "depth.txt")
    pairs = associate([d[0] for d in depth], [c[0] for c in colour], max_dt)
    if not pairs:
        raise _fail(folder / "depth.txt", f"no depth image has a colour image within {max_dt} s")
    first_d = _read_png(_image_path(folder, depth[pairs[0][0]][1], folder / "depth.txt", depth[pairs[0][0]][2]),
                        True)
    intr = _intrinsics(given, camera, folder, first_d.shape[1], first_d.shape[0])

    def frames() -> Iterator[Frame]:
        for i, c in pairs:
            d = _read_png(_image_path(folder, depth[i][1], folder / "depth.txt", depth[i][2]), True)
            rgb = _read_png(_image_path(folder, colour[c][1], folder / "rgb.txt", colour[c][2]), False)
            _check_sizes(folder / depth[i][1], d, rgb, "register depth to colour before exporting")
            if d.shape != first_d.shape:
                raise _fail(folder / depth[i][1], "image size changes within the recording")
            yield Frame(depth[i][0], depth_to_mm(d, scale), rgb)

    return intr, [depth[i][0] for i, _ in pairs], len(depth) - len(pairs), frames(), ()


def _png_pairs(folder: Path, given):
    camera = _camera_json(folder)
    scale = float(camera.get("depth_scale", PNG_DEPTH_SCALE))
    fps = float(camera.get("fps", 30.0))
    pairs: list[tuple[Path, Path]] = []
    depth_dir = folder / "depth"
    colour_dir = next((folder / d for d in COLOUR_DIRS if (folder / d).is_dir()), None)
    if depth_dir.is_dir() and colour_dir is not None:
        colours = {p.stem: p for p in colour_dir.iterdir() if p.suffix.lower() in (".png", ".jpg", ".jpeg")}
        for d in sorted(depth_dir.glob("*.png"), key=lambda p: _natural(p.name)):
            if d.stem in colours:
                pairs.append((d, colours[d.stem]))
        missing = len(list(depth_dir.glob("*.png"))) - len(pairs)
    else:
        depths = {p.name[:-len("_depth.png")]: p for p in folder.glob("*_depth.png")}
        for stem in sorted(depths, key=_natural):
            for tag in COLOUR_DIRS:
                c = folder / f"{stem}_{tag}.png"
                if c.exists():
                    pairs.append((depths[stem], c))
                    break
        missing = len(depths) - len(pairs)
    if not pairs:
        raise _fail(folder, "not a recording folder: expected rgb.txt and depth.txt (TUM RGB-D), rgb/ and "
                            "depth/ with images of the same names, or NAME_rgb.png beside NAME_depth.png")
    first = _read_png(pairs[0][0], True)
    intr = _intrinsics(given, camera, folder, first.shape[1], first.shape[0])

    def frames() -> Iterator[Frame]:
        for k, (d_path, c_path) in enumerate(pairs):
            d = _read_png(d_path, True)
            rgb = _read_png(c_path, False)
            _check_sizes(d_path, d, rgb, "register depth to colour before exporting")
            if d.shape != first.shape:
                raise _fail(d_path, "image size changes within the recording")
            yield Frame(k / fps, depth_to_mm(d, scale), rgb)

    return intr, [k / fps for k in range(len(pairs))], missing, frames(), ()


# ----------------------------------------------------------------------------------------------- ROS bags

_DEPTH_ENCODINGS = ("16uc1", "mono16", "32fc1")
_COLOUR_ENCODINGS = {"rgb8": cv2.COLOR_BGR2RGB, "bgr8": None, "rgba8": cv2.COLOR_RGBA2BGR,
                     "bgra8": cv2.COLOR_BGRA2BGR, "mono8": cv2.COLOR_GRAY2BGR, "8uc3": None}
IMAGE = "sensor_msgs/msg/Image"
COMPRESSED = "sensor_msgs/msg/CompressedImage"
INFO = "sensor_msgs/msg/CameraInfo"


def _stamp(msg, fallback_ns: int) -> float:
    header = getattr(msg, "header", None)
    stamp = getattr(header, "stamp", None)
    if stamp is not None:
        sec = getattr(stamp, "sec", None)
        nsec = getattr(stamp, "nanosec", getattr(stamp, "nsec", None))
        if sec is not None and nsec is not None and (sec or nsec):
            return float(sec) + float(nsec) * 1e-9
    return fallback_ns * 1e-9


def _image(msg, msgtype: str, depth: bool, where: str) -> np.ndarray:
    """A decoded `Image`/`CompressedImage`: depth as stored (uint16 mm or float32 m), colour as RGB."""
    if msgtype == COMPRESSED:
        data = np.asarray(msg.data, np.uint8)
        fmt = str(getattr(msg, "format", "")).lower()
        if depth and "compresseddepth" in fmt:
            data = data[12:]            # compressed_depth_image_transport's header precedes the PNG
        _check_encoded_size(data.tobytes(), where)
        image = cv2.imdecode(data, cv2.IMREAD_UNCHANGED)
        if image is None:
            raise _fail(where, f"cannot decode a compressed image ({fmt or 'no format'})")
        if depth:
            if image.ndim != 2:
                raise _fail(where, "the depth topic's images are not single-channel")
            return image
        if image.ndim == 2:
            image = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
        return cv2.cvtColor(image[..., :3], cv2.COLOR_BGR2RGB)
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    encoding = str(msg.encoding).lower()
    if not (0 < h <= MAX_SIDE and 0 < w <= MAX_SIDE):
        raise _fail(where, f"an image of {w}×{h} pixels (at most {MAX_SIDE} a side)")
    data = np.asarray(msg.data, np.uint8)
    channels = {"16uc1": (np.uint16, 1), "mono16": (np.uint16, 1), "32fc1": (np.float32, 1),
                "rgb8": (np.uint8, 3), "bgr8": (np.uint8, 3), "8uc3": (np.uint8, 3), "rgba8": (np.uint8, 4),
                "bgra8": (np.uint8, 4), "mono8": (np.uint8, 1)}.get(encoding)
    if channels is None or (depth and encoding not in _DEPTH_ENCODINGS) or \
            (not depth and encoding not in _COLOUR_ENCODINGS):
        kinds = ", ".join(_DEPTH_ENCODINGS if depth else _COLOUR_ENCODINGS)
        raise _fail(where, f"{'depth' if depth else 'colour'} images in encoding {msg.encoding!r}; "
                           f"expected one of {kinds}")
    dtype, n = channels
    row = w * n * np.dtype(dtype).itemsize
    if step < row or data.size < step * h:
        raise _fail(where, f"an image message of {data.size} bytes is too short for {w}×{h} {msg.encoding}")
    rows = data[:step * h].reshape(h, step)[:, :row]
    order = ">" if getattr(msg, "is_bigendian", 0) else "<"
    image = np.ascontiguousarray(rows).view(np.dtype(dtype).newbyteorder(order)).reshape(h, w, n)
    image = image.astype(dtype) if n > 1 else image.reshape(h, w).astype(dtype)
    if depth:
        return image
    code = _COLOUR_ENCODINGS[encoding]
    bgr = image if code is None else cv2.cvtColor(image, code)
    return cv2.cvtColor(np.ascontiguousarray(bgr), cv2.COLOR_BGR2RGB)


def _bag_paths(source: Path) -> list[Path]:
    if source.is_file() and source.suffix in (".db3", ".mcap"):
        return [source.parent]
    return [source]


def _pick_topics(reader, topics, where: str) -> tuple[str, str, str | None]:
    by_topic = {c.topic: c.msgtype for c in reader.connections}
    images = [t for t, m in by_topic.items() if m in (IMAGE, COMPRESSED)]
    infos = [t for t, m in by_topic.items() if m == INFO]
    if topics:
        for t in topics:
            if t not in by_topic:
                raise _fail(where, f"the bag has no topic {t!r} (topics: {', '.join(sorted(by_topic))})")
        colour, depth = topics[0], topics[1]
        info = topics[2] if len(topics) > 2 else None
        for t, want in ((colour, (IMAGE, COMPRESSED)), (depth, (IMAGE, COMPRESSED))):
            if by_topic[t] not in want:
                raise _fail(where, f"topic {t} carries {by_topic[t]}, not sensor_msgs/Image")
        if info is not None and by_topic[info] != INFO:
            raise _fail(where, f"topic {info} carries {by_topic[info]}, not sensor_msgs/CameraInfo")
    else:
        depth_like = [t for t in images if "depth" in t.lower()]
        colour_like = [t for t in images if t not in depth_like]
        if not depth_like or not colour_like:
            raise _fail(where, "cannot tell the colour and depth topics apart (image topics: "
                               f"{', '.join(images) or 'none'}); name them with --topics RGB,DEPTH[,INFO]")
        # prefer depth registered to the colour camera, and raw over rectified-only duplicates
        depth = sorted(depth_like, key=lambda t: (not any(k in t for k in ("registered", "aligned")), len(t)))[0]
        colour = sorted(colour_like, key=lambda t: ("compressed" in t, len(t)))[0]
        info = None
    if info is None and infos:
        def shared(a: str, b: str) -> int:
            return len(os.path.commonprefix([a.rsplit("/", 1)[0], b.rsplit("/", 1)[0]]))
        info = max(infos, key=lambda t: (shared(t, depth), shared(t, colour)))
    return colour, depth, info


def _bag(source: Path, given, topics, max_dt: float):
    from rosbags.highlevel import AnyReader, AnyReaderError
    from rosbags.typesys import Stores, get_typestore

    where = str(source)
    try:
        reader = AnyReader(_bag_paths(source), default_typestore=get_typestore(Stores.ROS2_HUMBLE))
        reader.open()
    except (AnyReaderError, FileNotFoundError, OSError, ValueError) as exc:
        raise _fail(where, f"cannot read the bag: {exc}") from None
    try:
        colour_t, depth_t, info_t = _pick_topics(reader, topics, where)
        conns = {c.topic: c for c in reader.connections}
        camera = None
        stamps: dict[str, list[float]] = {colour_t: [], depth_t: []}
        for conn, t_ns, raw in reader.messages([conns[colour_t], conns[depth_t]] +
                                               ([conns[info_t]] if info_t else [])):
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic == info_t:
                if camera is None:
                    k = np.asarray(getattr(msg, "k", getattr(msg, "K", ())), float).ravel()
                    if k.size == 9 and k[0] > 0 and k[4] > 0:
                        camera = {"fx": k[0], "fy": k[4], "cx": k[2], "cy": k[5]}
                continue
            stamps[conn.topic].append(_stamp(msg, t_ns))
        pairs = associate(stamps[depth_t], stamps[colour_t], max_dt)
        if not pairs:
            raise _fail(where, f"no depth image on {depth_t} has a colour image on {colour_t} within {max_dt} s")
        if given is None and camera is None:
            raise _fail(where, "no intrinsics: the bag has no usable CameraInfo topic; pass --intrinsics "
                               "FX,FY,CX,CY or name one with --topics RGB,DEPTH,INFO")
    except MgError:
        reader.close()
        raise
    except (AnyReaderError, KeyError, AttributeError, ValueError, TypeError) as exc:
        reader.close()
        raise _fail(where, f"cannot read the bag: {exc}") from None

    def frames() -> Iterator[Frame]:
        want_d = {i: k for k, (i, _) in enumerate(pairs)}
        want_c: dict[int, list[int]] = {}
        for k, (_, c) in enumerate(pairs):
            want_c.setdefault(c, []).append(k)
        got_d: dict[int, tuple[float, np.ndarray]] = {}
        got_c: dict[int, np.ndarray] = {}
        seen = {colour_t: 0, depth_t: 0}
        nxt = 0
        try:
            for conn, t_ns, raw in reader.messages([conns[colour_t], conns[depth_t]]):
                index = seen[conn.topic]
                seen[conn.topic] += 1
                if conn.topic == depth_t and index in want_d:
                    msg = reader.deserialize(raw, conn.msgtype)
                    got_d[want_d[index]] = (_stamp(msg, t_ns), _image(msg, conn.msgtype, True, where))
                elif conn.topic == colour_t and index in want_c:
                    msg = reader.deserialize(raw, conn.msgtype)
                    image = _image(msg, conn.msgtype, False, where)
                    for k in want_c[index]:
                        got_c[k] = image
                while nxt in got_d and nxt in got_c:
                    stamp, depth = got_d.pop(nxt)
                    rgb = got_c.pop(nxt)
                    _check_sizes(where, depth, rgb, "record the depth registered to colour (for example "
                                 "/camera/aligned_depth_to_color/image_raw or /camera/depth_registered/image_raw)")
                    yield Frame(stamp, depth_to_mm(depth, 1000.0), rgb)
                    nxt += 1
        finally:
            reader.close()

    values = given if given is not None else tuple(camera[k] for k in ("fx", "fy", "cx", "cy"))
    intr = Intrinsics(*(float(v) for v in values), 0, 0)
    return intr, [stamps[depth_t][i] for i, _ in pairs], len(stamps[depth_t]) - len(pairs), frames(), \
        tuple(t for t in (colour_t, depth_t, info_t) if t)


def source_kind(source: str | os.PathLike) -> str:
    """``tum``, ``png``, ``ros1`` or ``ros2`` for a source path; E819 when it is none of them."""
    path = Path(source)
    if not path.exists():
        raise _fail(path, "no such file or folder")
    if path.is_file():
        if path.suffix == ".bag":
            return "ros1"
        if path.suffix in (".db3", ".mcap"):
            return "ros2"
        raise _fail(path, "not a recording source: expected a TUM RGB-D or PNG folder, a ROS 1 .bag, or a ROS 2 "
                          "bag folder")
    if (path / "metadata.yaml").exists() or any(path.glob("*.db3")) or any(path.glob("*.mcap")):
        return "ros2"
    if (path / "rgb.txt").exists() or (path / "depth.txt").exists():
        return "tum"
    return "png"


def import_recording(source: str | os.PathLike, output: str | os.PathLike, *,
                     intrinsics: tuple[float, float, float, float] | None = None,
                     topics: tuple[str, ...] | None = None, max_dt: float = MAX_ASSOCIATION,
                     progress: Callable[[int, int], None] | None = None) -> ImportSummary:
    """Convert `source` (module docstring) into the recording `output`, atomically.

    `intrinsics` (fx, fy, cx, cy) overrides the source's; `topics` names (colour, depth[, info]) bag topics;
    `progress(done, total)` is called after each frame."""
    src = Path(source)
    kind = source_kind(src)
    if kind in ("ros1", "ros2"):
        intr, times, dropped, frames, used = _bag(src, intrinsics, topics, max_dt)
    elif topics:
        raise _fail(src, "--topics belongs to ROS bags")
    else:
        intr, times, dropped, frames, used = (_tum(src, intrinsics, max_dt) if kind == "tum"
                                              else _png_pairs(src, intrinsics))
    iterator = iter(frames)
    try:
        first = next(iterator)
    except StopIteration:
        raise _fail(src, "no frames") from None
    h, w = first.depth_mm.shape
    intr = Intrinsics(intr.fx, intr.fy, intr.cx, intr.cy, w, h)
    count = len(times)
    t0 = times[0]
    span = times[-1] - t0
    fps = (count - 1) / span if count > 1 and span > 0 else 30.0

    def all_frames() -> Iterator[tuple[np.ndarray, np.ndarray, None]]:
        for done, f in enumerate(_chain(first, iterator), 1):
            if f.depth_mm.shape != (h, w) or f.rgb.shape[:2] != (h, w):
                raise _fail(src, "image size changes within the recording")
            yield f.depth_mm, f.rgb, None
            if progress is not None:
                progress(done, count)

    header = {"frames": count, "width": w, "height": h, "fps": round(fps, 6), "intrinsics": intr.to_json(),
              "generator": "mgc vision import", "source": {"kind": kind, "path": str(src), "topics": list(used)}}
    check_header("<command line>" if intrinsics is not None else str(src), header)
    try:
        write_recording(output, header, all_frames(), stamps=[t - t0 for t in times])
    except MemoryError:
        raise _fail(src, "the images do not fit in memory") from None
    return ImportSummary(str(output), str(src), kind, count, w, h, intr.to_json(), dropped, span, used)


def _chain(first: Frame, rest: Iterator[Frame]) -> Iterator[Frame]:
    yield first
    yield from rest
