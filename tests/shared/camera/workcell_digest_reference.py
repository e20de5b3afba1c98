"""Independent implementation of the workcell digest (shared/wire/PROTOCOL.md 5.5.1), from the
page alone: struct.pack'ed fields and the textbook CRC-32C of tests/shared/wire. Used by
workcell_digest_vector.py (the page's example) and by the independent gateway of vigil-cam's
black-box test (tests/firmware/camera_app/gateway_peer.py)."""
import decimal
import math
import os
import struct
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "../wire"))
from crc32c_reference import crc32c  # noqa: E402


def q(v):
    """v x 1e6 in binary64, rounded to an integer with halves away from zero."""
    return int(decimal.Decimal(v * 1e6).to_integral_value(rounding=decimal.ROUND_HALF_UP))


def digest(volume, base_rows, urdf, guards):
    """volume: min x, y, z, max x, y, z; base_rows: the 3 x 4 rigid transform, row-major;
    urdf: the URDF file's bytes; guards: boxes as volume."""
    b = b"VWC1" + b"".join(struct.pack("<q", q(v)) for v in volume)
    b += b"".join(struct.pack("<q", q(v)) for row in base_rows for v in row)
    b += struct.pack("<Q", len(urdf)) + urdf
    boxes = sorted([q(v) for v in g] for g in guards)
    b += struct.pack("<Q", len(boxes)) + b"".join(struct.pack("<q", v) for g in boxes for v in g)
    c = crc32c(b)
    return 1 if c == 0 else c


def base_rows_from_xyz_rpy(xyz, rpy):
    """URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(rpy[0]), math.sin(rpy[0])
    cp, sp = math.cos(rpy[1]), math.sin(rpy[1])
    cy, sy = math.cos(rpy[2]), math.sin(rpy[2])
    r = [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
         [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
         [-sp, cp * sr, cp * cr]]
    return [r[i] + [xyz[i]] for i in range(3)]


def scenario_digest(path):
    """The digest of a scenario's workcell (hal/sim/SCENARIO.md), as vigil-cam --scenario runs it."""
    import yaml
    with open(path, encoding="utf-8") as f:
        s = yaml.safe_load(f)
    box = lambda b: [float(v) for v in b["min"]] + [float(v) for v in b["max"]]  # noqa: E731
    robot = s["robot"]
    base = robot.get("base") or {}
    rows = base_rows_from_xyz_rpy([float(v) for v in base.get("position", [0, 0, 0])],
                                  [float(v) for v in base.get("rpy", [0, 0, 0])])
    with open(os.path.join(os.path.dirname(path), robot["urdf"]), "rb") as f:
        urdf = f.read()
    return digest(box(s["monitored_volume"]), rows, urdf,
                  [box(g) for g in s.get("guarded_volumes") or []])
