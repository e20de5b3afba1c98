"""Independent implementation of the calibration digest (shared/wire/PROTOCOL.md 5.5.2), from the
page alone: struct.pack'ed fields and the textbook CRC-32C of tests/shared/wire. Used by
calibration_digest_vector.py (the page's example)."""
import os
import struct
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "../wire"))
from crc32c_reference import crc32c  # noqa: E402
from workcell_digest_reference import q  # noqa: E402


def calibration_digest(sensor, width, height, fx, fy, cx, cy, distortion, pose_rows, near_m,
                       far_m, fps):
    """sensor: "pmd" or "colour"; distortion: k1 k2 p1 p2 k3; pose_rows: camera_to_world, the
    3 x 4 rigid transform, row-major."""
    ints = [0 if sensor == "pmd" else 1, width, height]
    reals = [fx, fy, cx, cy] + list(distortion) + [v for row in pose_rows for v in row]
    reals += [near_m, far_m, fps]
    b = b"VCC1" + b"".join(struct.pack("<q", v) for v in ints)
    b += b"".join(struct.pack("<q", q(v)) for v in reals)
    assert len(b) == 220
    c = crc32c(b)
    return 1 if c == 0 else c
