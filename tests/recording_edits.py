"""Doctored recordings for the vision tests: a recording written again with one part painted out of its frames
from a given frame on (the pixels where only that part lies take the empty table's depth and colour of the
first frame), as a part the segmentation stops seeing (a bar of the table's colour, far from the camera)."""
from __future__ import annotations

from pathlib import Path

from vision import open_recording
from vision.recording import write_recording


def paint_out(source: Path, target: Path, object_id: str, start: int, truth: list[str]) -> None:
    """Write `source` to `target` with the object `object_id` (a header id such as ``"0.0"``) replaced by the
    empty table in every frame from `start` on, where nothing else lay under it in the first frame."""
    with open_recording(source) as rec:
        header = rec.header
        part = {o["id"]: o["mask_id"] for o in header["objects"]}[object_id]
        empty_depth, empty_rgb = rec.frame(0)
        empty = rec.mask(0) == 0
        frames = []
        for i in range(rec.frames):
            depth, rgb = (a.copy() for a in rec.frame(i))
            mask = rec.mask(i)
            if i >= start:
                gone = (mask == part) & empty
                depth[gone], rgb[gone] = empty_depth[gone], empty_rgb[gone]
            frames.append((depth, rgb, mask))
    write_recording(target, header, frames, truth=list(truth))
