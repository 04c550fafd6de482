"""Test helper: a recording of the project's format written out as the sources `mgc vision import` reads —
a TUM RGB-D folder, a folder of PNG pairs with a camera JSON, a ROS 1 bag and a ROS 2 bag (rosbags' writers)."""
from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np

from vision import open_recording

T0 = 1305031102.0
"""Start time of exported streams (seconds; a TUM-like epoch)."""


def _frames(rec_path):
    with open_recording(rec_path) as rec:
        header = rec.header
        stamps = rec.stamps()
        for i in range(rec.frames):
            depth, rgb = rec.frame(i)
            yield header, T0 + float(stamps[i]), depth, rgb


def _camera(header: dict, **extra) -> str:
    k = header["intrinsics"]
    return json.dumps({"fx": k["fx"], "fy": k["fy"], "cx": k["cx"], "cy": k["cy"], **extra})


def export_tum(rec_path, folder: Path, colour_delay: float = 0.004) -> Path:
    """TUM layout: rgb/ and depth/ PNGs named by timestamp, rgb.txt and depth.txt, depth 5000 per metre; the
    colour stream is `colour_delay` seconds late (association must still pair them)."""
    (folder / "rgb").mkdir(parents=True)
    (folder / "depth").mkdir()
    rgb_lines, depth_lines = ["# color images", "# timestamp filename"], ["# depth maps", "# timestamp filename"]
    header = None
    for header, t, depth, rgb in _frames(rec_path):
        tc = t + colour_delay
        cv2.imwrite(str(folder / "rgb" / f"{tc:.6f}.png"), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
        d5000 = np.clip(depth.astype(np.uint32) * 5, 0, 65535).astype(np.uint16)
        cv2.imwrite(str(folder / "depth" / f"{t:.6f}.png"), d5000)
        rgb_lines.append(f"{tc:.6f} rgb/{tc:.6f}.png")
        depth_lines.append(f"{t:.6f} depth/{t:.6f}.png")
    (folder / "rgb.txt").write_text("\n".join(rgb_lines) + "\n", encoding="utf-8")
    (folder / "depth.txt").write_text("\n".join(depth_lines) + "\n", encoding="utf-8")
    (folder / "camera.json").write_text(_camera(header), encoding="utf-8")
    return folder


def export_png_pairs(rec_path, folder: Path) -> Path:
    """NAME_rgb.png beside NAME_depth.png (millimetres) and camera.json with fps."""
    folder.mkdir(parents=True)
    header = None
    for i, (header, _, depth, rgb) in enumerate(_frames(rec_path)):
        cv2.imwrite(str(folder / f"frame{i}_rgb.png"), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
        cv2.imwrite(str(folder / f"frame{i}_depth.png"), depth)
    (folder / "camera.json").write_text(_camera(header, fps=header.get("fps", 30.0), depth_scale=1000),
                                        encoding="utf-8")
    return folder


def _messages(typestore, header: dict, t: float, depth: np.ndarray, rgb: np.ndarray, ros1: bool,
              depth_metres: bool):
    types = typestore.types
    sec, nsec = int(t), int(round((t - int(t)) * 1e9))
    stamp = types["builtin_interfaces/msg/Time"](sec, nsec)
    head = (types["std_msgs/msg/Header"](0, stamp, "camera_rgb_optical_frame") if ros1
            else types["std_msgs/msg/Header"](stamp, "camera_rgb_optical_frame"))
    h, w = depth.shape
    image = types["sensor_msgs/msg/Image"]
    colour = image(head, h, w, "rgb8", 0, w * 3, np.ascontiguousarray(rgb).reshape(-1))
    if depth_metres:
        metres = np.where(depth > 0, depth.astype(np.float32) / 1000, np.nan).astype(np.float32)
        dmsg = image(head, h, w, "32FC1", 0, w * 4, metres.view(np.uint8).reshape(-1))
    else:
        dmsg = image(head, h, w, "16UC1", 0, w * 2, np.ascontiguousarray(depth).view(np.uint8).reshape(-1))
    k = header["intrinsics"]
    K = np.array([k["fx"], 0, k["cx"], 0, k["fy"], k["cy"], 0, 0, 1], float)
    roi = types["sensor_msgs/msg/RegionOfInterest"](0, 0, 0, 0, False)
    P = np.array([k["fx"], 0, k["cx"], 0, 0, k["fy"], k["cy"], 0, 0, 0, 1, 0], float)
    info = types["sensor_msgs/msg/CameraInfo"](head, h, w, "plumb_bob", np.zeros(5), K, np.eye(3).ravel(), P, 0, 0,
                                               roi)
    return colour, dmsg, info


TOPICS = ("/camera/rgb/image_color", "/camera/depth_registered/image_raw", "/camera/rgb/camera_info")


def export_ros_bag(rec_path, target: Path, ros1: bool, depth_metres: bool = False) -> Path:
    """A ROS 1 bag (`target` ends in .bag) or a ROS 2 bag folder with colour, registered depth and camera info
    on Kinect-under-ROS topic names; depth as 16UC1 millimetres or 32FC1 metres."""
    from rosbags.typesys import Stores, get_typestore

    if ros1:
        from rosbags.rosbag1 import Writer
        typestore = get_typestore(Stores.ROS1_NOETIC)
        writer = Writer(target)
        serialize = typestore.serialize_ros1
    else:
        from rosbags.rosbag2 import Writer
        typestore = get_typestore(Stores.ROS2_HUMBLE)
        writer = Writer(target, version=9)
        serialize = typestore.serialize_cdr
    with writer:
        conns = [writer.add_connection(TOPICS[0], "sensor_msgs/msg/Image", typestore=typestore),
                 writer.add_connection(TOPICS[1], "sensor_msgs/msg/Image", typestore=typestore),
                 writer.add_connection(TOPICS[2], "sensor_msgs/msg/CameraInfo", typestore=typestore)]
        for header, t, depth, rgb in _frames(rec_path):
            msgs = _messages(typestore, header, t, depth, rgb, ros1, depth_metres)
            ns = int(round(t * 1e9))
            for conn, msg, delay in zip(conns, msgs, (3_000_000, 0, 1_000_000)):
                writer.write(conn, ns + delay, serialize(msg, conn.msgtype))
    return target
