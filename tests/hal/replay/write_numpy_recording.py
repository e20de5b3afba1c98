#!/usr/bin/env python3
"""Writes recordings with numpy (np.save) and OpenCV (cv2.imwrite), writers independent of
Vigil's recorder, for the replay test ReplayNumpyOpenCv (tests/hal/replay/test_replay.cpp),
which recomputes the same formulas:

  pmd_npy/: range_m (.npy float32) = 0.5 + 0.01 x + 0.02 y + 0.1 k, NaN where (x + y + k) % 7 == 0;
            valid (PGM uint8) 255 / 0 likewise; amplitude (.npy float32) = x / 160
  pmd_mm/:  range_mm (16-bit PGM) = round(range_m * 1000), 0 where invalid; valid as above
  col/:     bayer (PGM uint8, 640x480) = (7 x + 3 y) % 256

usage: write_numpy_recording.py DIR
"""
import os
import sys

import cv2
import numpy as np

HEADER = """format_version: 1
id: {id}
type: {type}
level: 2
width: {w}
height: {h}
fps: {fps}
intrinsics: {{fx: {fx}, fy: {fx}, cx: {cx}, cy: {cy}}}
camera_matrix: [[{fx}, 0, {cx}], [0, {fx}, {cy}], [0, 0, 1]]
distortion: [0, 0, 0, 0, 0]
camera_to_world:
  - [1, 0, 0, 0]
  - [0, 1, 0, 0]
  - [0, 0, 1, 2]
  - [0, 0, 0, 1]
near_m: 0.1
far_m: 7.5
units: {{length: m, time: s, angle: rad}}
"""

KINDS = {
    "range_mm": "{format: pgm, dtype: uint16, unit: mm, invalid: 0}",
    "valid": "{format: pgm, dtype: uint8, valid: 255, invalid: 0}",
    "range_m": "{format: npy, dtype: float32, unit: m, invalid: \"NaN\"}",
    "amplitude": "{format: npy, dtype: float32}",
    "bayer": "{format: pgm, dtype: uint8, pattern: RGGB}",
}
EXT = {"range_mm": "pgm", "valid": "pgm", "range_m": "npy", "amplitude": "npy", "bayer": "pgm"}


def pmd_planes(k):
    y, x = np.mgrid[0:120, 0:160]
    xf, yf = x.astype(np.float32), y.astype(np.float32)
    # float32 throughout, in the order the test evaluates it
    rng = np.float32(0.5) + np.float32(0.01) * xf + np.float32(0.02) * yf + np.float32(0.1) * np.float32(k)
    valid = (x + y + k) % 7 != 0
    range_m = np.where(valid, rng, np.float32(np.nan)).astype(np.float32)
    mm = np.where(valid, np.round(rng.astype(np.float64) * 1000.0), 0).astype(np.uint16)
    amplitude = (xf / np.float32(160)).astype(np.float32)
    return {"range_m": range_m, "valid": np.where(valid, 255, 0).astype(np.uint8),
            "range_mm": mm, "amplitude": amplitude}


def write_camera(root, cam_id, cam_type, kinds, frames, planes_of):
    d = os.path.join(root, cam_id)
    os.makedirs(d, exist_ok=True)
    w, h, fps = (160, 120, 10) if cam_type == "pmd" else (640, 480, 30)
    text = HEADER.format(id=cam_id, type=cam_type, w=w, h=h, fps=fps, fx=220 if w == 160 else 320,
                         cx=(w - 1) / 2, cy=(h - 1) / 2)
    if cam_type == "colour":
        text += "bayer_pattern: RGGB\n"
    text += "files:\n" + "".join("  %s: %s\n" % (k, KINDS[k]) for k in kinds)
    text += "frames:\n"
    for k in range(frames):
        planes = planes_of(k)
        names = {}
        for kind in kinds:
            name = "%s_%06d.%s" % (kind, k, EXT[kind])
            path = os.path.join(d, name)
            if EXT[kind] == "npy":
                np.save(path, planes[kind])
            elif not cv2.imwrite(path, planes[kind]):
                sys.exit("cv2.imwrite failed: " + path)
            names[kind] = name
        files = ", ".join("%s: %s" % (kk, vv) for kk, vv in names.items())
        text += "  - {index: %d, t: %.9f, files: {%s}}\n" % (k, k / fps, files)
    text += "frame_count: %d\n" % frames
    with open(os.path.join(d, "camera.yaml"), "w") as f:
        f.write(text)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    root = sys.argv[1]
    write_camera(root, "pmd_npy", "pmd", ["range_m", "valid", "amplitude"], 2, pmd_planes)
    write_camera(root, "pmd_mm", "pmd", ["range_mm", "valid"], 2, pmd_planes)
    y, x = np.mgrid[0:480, 0:640]
    write_camera(root, "col", "colour", ["bayer"], 1,
                 lambda k: {"bayer": ((7 * x + 3 * y) % 256).astype(np.uint8)})
    # Independent read-back: what OpenCV and numpy themselves read from the files.
    assert cv2.imread(os.path.join(root, "pmd_mm", "range_mm_000000.pgm"), cv2.IMREAD_ANYDEPTH).dtype == np.uint16
    assert np.load(os.path.join(root, "pmd_npy", "range_m_000001.npy")).shape == (120, 160)


if __name__ == "__main__":
    main()
