#!/usr/bin/python3
"""Checks a vigil-sim recording with independent readers: numpy (np.load), OpenCV (cv2.imread)
and PyYAML. Layout and formats: hal/sim/RECORDING.md.

  check_recording.py DIR
      checks an existing recording.
  check_recording.py --run VIGIL_SIM --scenario FILE [--frames N]
      records FILE with VIGIL_SIM (--record-truth) into a temporary folder, checks it, removes it.

Needs Debian's python3-numpy, python3-opencv, python3-yaml (run with /usr/bin/python3).
Exit status 0 when the recording is consistent, 1 otherwise (every problem is printed).
"""
import argparse
import math
import os
import shutil
import subprocess
import sys
import tempfile

import cv2
import numpy as np
import yaml


class Checker:
    def __init__(self):
        self.problems = []

    def expect(self, ok, what):
        if not ok:
            self.problems.append(what)
        return ok


def check_camera(c, root, cam_id):
    folder = os.path.join(root, cam_id)
    path = os.path.join(folder, "camera.yaml")
    if not c.expect(os.path.isfile(path), f"{path}: missing"):
        return 0, 0
    with open(path) as f:
        meta = yaml.safe_load(f)
    where = f"{cam_id}/camera.yaml"
    c.expect(meta.get("format_version") == 1, f"{where}: format_version is not 1")
    c.expect(meta.get("id") == cam_id, f"{where}: id {meta.get('id')!r} != folder {cam_id!r}")
    kind = meta.get("type")
    if not c.expect(kind in ("pmd", "colour"), f"{where}: type {kind!r}"):
        return 0, 0
    w, h, fps = meta.get("width"), meta.get("height"), meta.get("fps")
    if not c.expect(isinstance(w, int) and isinstance(h, int) and w > 0 and h > 0,
                    f"{where}: width/height {w}x{h}"):
        return 0, 0
    c.expect(isinstance(fps, (int, float)) and fps > 0, f"{where}: fps {fps}")
    c.expect(isinstance(meta.get("level"), int) and 0 <= meta["level"] <= 5, f"{where}: level")

    k = meta["intrinsics"]
    K = np.array(meta["camera_matrix"], dtype=np.float64)
    c.expect(K.shape == (3, 3), f"{where}: camera_matrix shape {K.shape}")
    c.expect(np.allclose(K, [[k["fx"], 0, k["cx"]], [0, k["fy"], k["cy"]], [0, 0, 1]], rtol=0, atol=0),
             f"{where}: camera_matrix disagrees with intrinsics")
    c.expect(len(meta["distortion"]) == 5, f"{where}: distortion needs 5 coefficients")
    T = np.array(meta["camera_to_world"], dtype=np.float64)
    if c.expect(T.shape == (4, 4), f"{where}: camera_to_world shape {T.shape}"):
        R = T[:3, :3]
        c.expect(np.allclose(R.T @ R, np.eye(3), atol=1e-9) and abs(np.linalg.det(R) - 1) < 1e-9,
                 f"{where}: camera_to_world rotation is not a rotation")
        c.expect(np.array_equal(T[3], [0, 0, 0, 1]), f"{where}: camera_to_world last row")
    if kind == "colour":
        c.expect(meta.get("bayer_pattern") == "RGGB", f"{where}: bayer_pattern")

    frames = meta.get("frames") or []
    c.expect(meta.get("frame_count") == len(frames),
             f"{where}: frame_count {meta.get('frame_count')} != {len(frames)} frames (incomplete?)")
    # The first background_frames frames show the empty cell (RECORDING.md): their truth images,
    # when recorded, hold nothing but "none" (0) and "background" (1).
    background = meta.get("background_frames", 0)
    c.expect(isinstance(background, int) and 0 <= background <= len(frames),
             f"{where}: background_frames {background!r} not in 0..{len(frames)}")
    truth_ids = meta.get("truth_ids") or {}
    truth_max = max(truth_ids) if truth_ids else None
    for i, fr in enumerate(frames):
        fw = f"{where}: frames[{i}]"
        c.expect(fr["index"] == i, f"{fw}: index {fr['index']} (expected {i})")
        c.expect(abs(fr["t"] - fr["index"] / fps) <= 1e-9, f"{fw}: t {fr['t']} != index / fps")
        files = fr["files"]
        for name in files.values():
            c.expect(os.path.isfile(os.path.join(folder, name)), f"{fw}: missing file {name}")
        if kind == "pmd":
            mm = cv2.imread(os.path.join(folder, files["range_mm"]), cv2.IMREAD_ANYDEPTH)
            valid = cv2.imread(os.path.join(folder, files["valid"]), cv2.IMREAD_UNCHANGED)
            rng = np.load(os.path.join(folder, files["range_m"]))
            amp = np.load(os.path.join(folder, files["amplitude"]))
            ok = c.expect(mm is not None and mm.dtype == np.uint16 and mm.shape == (h, w),
                          f"{fw}: range_mm must be uint16 {h}x{w}")
            ok &= c.expect(valid is not None and valid.dtype == np.uint8 and valid.shape == (h, w),
                           f"{fw}: valid must be uint8 {h}x{w}")
            ok &= c.expect(rng.dtype == np.float32 and rng.shape == (h, w),
                           f"{fw}: range_m must be float32 {h}x{w}, got {rng.dtype} {rng.shape}")
            ok &= c.expect(amp.dtype == np.float32 and amp.shape == (h, w),
                           f"{fw}: amplitude must be float32 {h}x{w}")
            if not ok:
                continue
            c.expect(set(np.unique(valid)) <= {0, 255}, f"{fw}: valid has values other than 0/255")
            v = valid == 255
            c.expect(np.array_equal(v, mm > 0), f"{fw}: valid mask != (range_mm > 0)")
            c.expect(np.array_equal(v, np.isfinite(rng)), f"{fw}: valid mask != isfinite(range_m)")
            # Rounded half away from zero (C's round(); numpy's rounds half to even): ranges that
            # are odd multiples of 1/16 m are exact ties.
            mm_exact = rng[v].astype(np.float64) * 1000.0
            rounded = np.where(mm_exact - np.floor(mm_exact) == 0.5, np.floor(mm_exact) + 1.0,
                               np.round(mm_exact))
            want = np.clip(rounded, 1, 65535)
            c.expect(np.array_equal(mm[v].astype(np.float64), want),
                     f"{fw}: range_mm != round(range_m * 1000)")
            c.expect(bool(np.all(rng[v] > 0)), f"{fw}: non-positive valid range")
            c.expect(bool(np.all((amp >= 0) & (amp <= 1))), f"{fw}: amplitude outside 0..1")
        else:
            raw = cv2.imread(os.path.join(folder, files["bayer"]), cv2.IMREAD_UNCHANGED)
            if c.expect(raw is not None and raw.dtype == np.uint8 and raw.shape == (h, w),
                        f"{fw}: bayer must be uint8 {h}x{w}"):
                bgr = cv2.cvtColor(raw, cv2.COLOR_BayerBG2BGR)  # RGGB in OpenCV's naming
                c.expect(bgr.shape == (h, w, 3), f"{fw}: demosaic failed")
        if "truth" in files:
            tr = cv2.imread(os.path.join(folder, files["truth"]), cv2.IMREAD_ANYDEPTH)
            if c.expect(tr is not None and tr.dtype == np.uint16 and tr.shape == (h, w),
                        f"{fw}: truth must be uint16 {h}x{w}") and \
                    c.expect(truth_max is not None, f"{where}: truth images without truth_ids"):
                c.expect(int(tr.max()) <= truth_max, f"{fw}: truth id {int(tr.max())} > {truth_max}")
                if isinstance(background, int) and i < background:
                    c.expect(int(tr.max()) <= 1,
                             f"{fw}: an empty-cell frame shows truth id {int(tr.max())}")
    background = background if isinstance(background, int) else 0
    return len(frames) - background, background


def check_recording(root):
    c = Checker()
    index_path = os.path.join(root, "recording.yaml")
    if not os.path.isfile(index_path):
        return [f"{index_path}: missing"], {}, {}
    with open(index_path) as f:
        index = yaml.safe_load(f)
    c.expect(index.get("format_version") == 1, "recording.yaml: format_version is not 1")
    cameras = index.get("cameras") or []
    c.expect(len(cameras) > 0, "recording.yaml: no cameras")
    counts, backgrounds = {}, {}
    for cam_id in cameras:
        counts[cam_id], backgrounds[cam_id] = check_camera(c, root, cam_id)
    return c.problems, counts, backgrounds


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", nargs="?", help="recording folder to check")
    ap.add_argument("--run", metavar="VIGIL_SIM", help="record first with this vigil-sim binary")
    ap.add_argument("--scenario", help="scenario for --run")
    ap.add_argument("--frames", type=int, default=3, help="frames per camera for --run (default 3)")
    args = ap.parse_args()
    if bool(args.dir) == bool(args.run) or (args.run and not args.scenario):
        ap.error("give DIR, or --run VIGIL_SIM --scenario FILE")

    tmp = None
    root = args.dir
    try:
        if args.run:
            tmp = tempfile.mkdtemp(prefix="vigil_check_recording_")
            root = os.path.join(tmp, "rec")
            cmd = [args.run, "--scenario", args.scenario, "--record", root,
                   "--frames", str(args.frames), "--record-truth"]
            r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            if r.returncode != 0:
                print(f"FAIL: {' '.join(cmd)} exited {r.returncode}: {r.stderr.strip()}")
                return 1
        problems, counts, backgrounds = check_recording(root)
        if args.run:
            for cam_id, n in counts.items():
                if n != args.frames:
                    problems.append(f"{cam_id}: {n} scenario frames recorded (after the empty-cell "
                                    f"frames), expected {args.frames}")
                if backgrounds[cam_id] == 0:
                    problems.append(f"{cam_id}: no empty-cell frames recorded (background_frames)")
        for p in problems:
            print("FAIL:", p)
        if problems:
            return 1
        total = sum(counts.values())
        print(f"OK: {len(counts)} cameras, {total} scenario frames: " +
              ", ".join(f"{k}={v} (after {backgrounds[k]} empty-cell)" for k, v in counts.items()))
        return 0
    finally:
        if tmp:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
