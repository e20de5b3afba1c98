#!/usr/bin/env python3
"""Independent CRC-32C oracle for test_crc32c.cpp: for every file named on the command line,
print its CRC-32C as 8 hex digits. Written from the textbook (non-reflected) definition with the
normal polynomial 0x1EDC6F41, reflecting input bytes and the result explicitly, so that it shares
nothing with the reflected table-driven code under test."""
import sys

POLY = 0x1EDC6F41


def reflect(v, bits):
    return int(format(v, "0{}b".format(bits))[::-1], 2)


def crc32c(data):
    crc = 0xFFFFFFFF
    for byte in data:
        crc ^= reflect(byte, 8) << 24
        for _ in range(8):
            crc = ((crc << 1) ^ POLY) & 0xFFFFFFFF if crc & 0x80000000 else (crc << 1) & 0xFFFFFFFF
    return reflect(crc, 32) ^ 0xFFFFFFFF


if __name__ == "__main__":
    if len(sys.argv) == 1:
        assert crc32c(b"123456789") == 0xE3069283
        print("check value ok")
    for path in sys.argv[1:]:
        with open(path, "rb") as f:
            print("{:08x}".format(crc32c(f.read())))
