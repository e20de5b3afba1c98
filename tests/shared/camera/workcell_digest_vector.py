#!/usr/bin/env python3
"""The workcell digest of shared/wire/PROTOCOL.md 5.5.1's example, by an independent
implementation (workcell_digest_reference.py), must be the digest the page states (which
test_workcell_digest.cpp asserts for the C++ implementation).
usage: workcell_digest_vector.py PROTOCOL.md"""
import sys

from protocol_vector import check
from workcell_digest_reference import digest


def main():
    d = digest([-2.5, -2.5, 0.0, 2.5, 2.5, 2.5],
               [[0, -1, 0, 0.1], [1, 0, 0, -0.2], [0, 0, 1, 0.0]],
               b'<robot name="r"/>\n',
               [[0.5, -0.8, 0.0, 0.8, 0.8, 0.5], [-0.8, -0.8, 0.0, 0.8, 0.8, 0.5]])
    return check(d, sys.argv[1], "example's digest is")


if __name__ == "__main__":
    sys.exit(main())
