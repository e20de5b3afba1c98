#!/usr/bin/env python3
"""Independent sender written from PROTOCOL.md alone (struct.pack, no shared code), for
test_interop.cpp: writes the datagrams of three messages from source 5 to the file named on the
command line, each datagram prefixed by its length as u16 little-endian:
  seq 40: raw depth image 8 x 5 (pixel i valid unless i % 3 == 0, range 0.25 * i), sent with
          100-byte datagrams, fragments in reverse order;
  seq 41: object pixels, depth, 10 x 8 image: object (detected) (1,2,0.5) (3,4,1.5); object
          (unseen, merged) (7,7,0.0);
  seq 43: minimum distance 0.875, robot point (1, 2, 3), object point (-1, 0.5, 0.25), flags 1,
          object count 2, frame flags 1 (degraded), robot state sequence 9, closest detected
          object 1.5 at (0.5, -0.5, 1);
  seq 44: raw depth image 8 x 5 with amplitude (revision 2, format 3): as seq 40, amplitude
          0.125 * (i % 8) where valid (0 where invalid);
  seq 45: object points with amplitude (revision 2), depth: one detected object, near point
          (1, 2, 3), far point (2, 4, 6), amplitude 0.75;
  seq 46: foreground thresholds 4 x 3 (revision 3, type 6), generation 3: pixel i's threshold
          0.5 * i, pixel 5's +infinity (unknown background);
  seq 47: segmentation image 4 x 3, depth with amplitude, frame info thresholds generation 3:
          range 1.0 + i, amplitude 0.5, every pixel valid, pixel 2 foreground."""
import os
import struct
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from crc32c_reference import crc32c  # noqa: E402

SOURCE, SESSION = 5, 0x1234


def frame_info(frame, robot_seq=0xFFFFFFFF, flags=0, camera=0, thresholds=0):
    return struct.pack("<IIHBB", frame, robot_seq, flags, camera, thresholds)


def message(ptype, seq, capture, send, payload, dest=0):
    head = struct.pack("<4sBBHHHIIIQQ", b"VIGM", 1, ptype, SOURCE, dest, 0, SESSION, seq,
                       len(payload), capture, send)
    return head + struct.pack("<I", crc32c(head + payload)) + payload


def datagrams(msg, max_datagram=1472):
    length = len(msg)
    stride = min(max_datagram - 32, 65535)
    if length <= stride:
        stride = length
    count = -(-length // stride)
    source, = struct.unpack_from("<H", msg, 6)
    session, seq = struct.unpack_from("<II", msg, 12)
    out = []
    for i in range(count):
        piece = msg[i * stride:(i + 1) * stride]
        head = struct.pack("<4sBBHIIIHHHH", b"VIGD", 1, 0, source, session, seq, length, i, count,
                           stride, 0)
        out.append(head + struct.pack("<I", crc32c(head + piece)) + piece)
    return out


def bit_plane(bits):
    plane = bytearray((len(bits) + 7) // 8)
    for i, b in enumerate(bits):
        if b:
            plane[i // 8] |= 1 << (i % 8)
    return bytes(plane)


def main(path):
    n = 8 * 5
    valid = [i % 3 != 0 for i in range(n)]
    ranges = b"".join(struct.pack("<f", 0.25 * i if valid[i] else 0.0) for i in range(n))
    raw = frame_info(1) + struct.pack("<HHBBH", 8, 5, 1, 0, 0) + ranges + bit_plane(valid)

    pixels = (frame_info(2) + struct.pack("<HHHBB", 10, 8, 2, 1, 0) +
              struct.pack("<IBBH", 2, 0, 0, 0) + struct.pack("<HHf", 1, 2, 0.5) +
              struct.pack("<HHf", 3, 4, 1.5) +
              struct.pack("<IBBH", 1, 1, 1, 0) + struct.pack("<HHf", 7, 7, 0.0))

    distance = (frame_info(3, 9, 1, 0) + struct.pack("<f", 0.875) +
                struct.pack("<fff", 1, 2, 3) + struct.pack("<fff", -1, 0.5, 0.25) +
                struct.pack("<HH", 1, 2) + struct.pack("<f", 1.5) +
                struct.pack("<fff", 0.5, -0.5, 1))

    amplitude = b"".join(struct.pack("<f", 0.125 * (i % 8) if valid[i] else 0.0) for i in range(n))
    raw_amp = (frame_info(4) + struct.pack("<HHBBH", 8, 5, 3, 0, 0) + ranges + amplitude +
               bit_plane(valid))

    points_amp = (frame_info(5) + struct.pack("<HBB", 1, 1, 0) + struct.pack("<IBBH", 2, 0, 0, 0) +
                  struct.pack("<fff", 1, 2, 3) + struct.pack("<fff", 2, 4, 6) +
                  struct.pack("<f", 0.75))

    thresholds = (struct.pack("<BBHHH", 3, 0, 0, 4, 3) +
                  b"".join(struct.pack("<f", float("inf") if i == 5 else 0.5 * i)
                           for i in range(12)))

    segmentation = (frame_info(6, thresholds=3) + struct.pack("<HHBBH", 4, 3, 2, 0, 0) +
                    b"".join(struct.pack("<f", 1.0 + i) for i in range(12)) +
                    b"".join(struct.pack("<f", 0.5) for i in range(12)) +
                    bit_plane([True] * 12) + bit_plane([i == 2 for i in range(12)]))

    stream = list(reversed(datagrams(message(0, 40, 1000, 2000, raw), 100)))
    stream += datagrams(message(2, 41, 3000, 4000, pixels))
    stream += datagrams(message(5, 43, 5000, 6000, distance))
    stream += datagrams(message(0, 44, 7000, 8000, raw_amp))
    stream += datagrams(message(3, 45, 9000, 9500, points_amp))
    stream += datagrams(message(6, 46, 9600, 9700, thresholds))
    stream += datagrams(message(1, 47, 9800, 9900, segmentation))
    with open(path, "wb") as f:
        for d in stream:
            f.write(struct.pack("<H", len(d)) + d)


if __name__ == "__main__":
    main(sys.argv[1])
