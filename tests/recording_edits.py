"""Doctored recordings for the vision tests: a recording written again with one part painted out of a range of
its frames (the pixels where only that part lies take the empty table's depth and colour of the first or the
last frame), as a part the segmentation stops seeing (a bar of the table's colour, far from the camera) or
does not see until it is found (a screw of the table's colour), or
with a copy of a part painted in elsewhere in one frame, as a part read once where none is."""
from __future__ import annotations

from pathlib import Path

from vision import open_recording
from vision.recording import write_recording


def paint_out(source: Path, target: Path, object_id: str, start: int, truth: list[str],
              end: int | None = None, empty: int = 0) -> None:
    """Write `source` to `target` with the object `object_id` (a header id such as ``"0.0"``) replaced by the
    empty table in every frame from `start` on (up to `end`, excluded, if given), where nothing lay in frame
    `empty` (the first; -1 for the last, where a part of the parts area has left its place)."""
    with open_recording(source) as rec:
        header = rec.header
        part = {o["id"]: o["mask_id"] for o in header["objects"]}[object_id]
        empty = empty % rec.frames
        empty_depth, empty_rgb = rec.frame(empty)
        empty = rec.mask(empty) == 0
        frames = []
        for i in range(rec.frames):
            depth, rgb = (a.copy() for a in rec.frame(i))
            mask = rec.mask(i)
            if i >= start and (end is None or i < end):
                gone = (mask == part) & empty
                depth[gone], rgb[gone] = empty_depth[gone], empty_rgb[gone]
            frames.append((depth, rgb, mask))
    write_recording(target, header, frames, truth=list(truth))


def paint_in(source: Path, target: Path, donor_id: str, onto_id: str, frame: int, truth: list[str]) -> None:
    """Write `source` to `target` with, in frame `frame` only, a copy of the object `donor_id` (a screw's
    head: its depth and colour) laid at the middle of the object `onto_id` (a bar's centre hole), its depth
    raised by what the donor stands on against the middle of `onto_id`: a head read once where none is."""
    import numpy as np
    from scipy import ndimage

    with open_recording(source) as rec:
        header = rec.header
        ids = {o["id"]: o["mask_id"] for o in header["objects"]}
        frames = [tuple(a.copy() for a in rec.frame(i)) + (rec.mask(i),) for i in range(rec.frames)]
    depth, rgb, mask = frames[frame]
    donor, onto = mask == ids[donor_id], mask == ids[onto_id]
    dv, du = np.nonzero(donor)
    ov, ou = np.nonzero(onto)
    shift_v, shift_u = int(round(ov.mean() - dv.mean())), int(round(ou.mean() - du.mean()))
    ring = ndimage.binary_dilation(donor, iterations=3) & ~donor & (mask > 0)
    near = onto & (np.hypot(*np.meshgrid(np.arange(mask.shape[1]) - ou.mean(),
                                         np.arange(mask.shape[0]) - ov.mean())) < 6)
    lift = int(np.median(depth[near])) - int(np.median(depth[ring]))
    depth, rgb = depth.copy(), rgb.copy()
    depth[dv + shift_v, du + shift_u] = depth[dv, du].astype(np.int64) + lift
    rgb[dv + shift_v, du + shift_u] = rgb[dv, du]
    frames[frame] = (depth, rgb, mask)
    write_recording(target, header, frames, truth=list(truth))
