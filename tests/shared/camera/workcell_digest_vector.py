#!/usr/bin/env python3
"""The workcell digest of shared/wire/PROTOCOL.md 5.5.1's example, by an independent
implementation (workcell_digest_reference.py), must be the digest the page states (which
test_workcell_digest.cpp asserts for the C++ implementation).
usage: workcell_digest_vector.py PROTOCOL.md"""
import re
import sys

from workcell_digest_reference import digest


def main():
    d = digest([-2.5, -2.5, 0.0, 2.5, 2.5, 2.5],
               [[0, -1, 0, 0.1], [1, 0, 0, -0.2], [0, 0, 1, 0.0]],
               b'<robot name="r"/>\n',
               [[0.5, -0.8, 0.0, 0.8, 0.8, 0.5], [-0.8, -0.8, 0.0, 0.8, 0.8, 0.5]])
    with open(sys.argv[1], encoding="utf-8") as f:
        m = re.search(r"example's digest is `0x([0-9A-F]{8})`", f.read())
    if not m:
        print("PROTOCOL.md states no example digest")
        return 1
    stated = int(m.group(1), 16)
    print(f"computed 0x{d:08X}, PROTOCOL.md states 0x{stated:08X}")
    return 0 if d == stated else 1


if __name__ == "__main__":
    sys.exit(main())
