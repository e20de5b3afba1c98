#!/usr/bin/env python3
"""The calibration digest of shared/wire/PROTOCOL.md 5.5.2's example, by an independent
implementation (calibration_digest_reference.py), must be the digest the page states (which
test_calibration_digest.cpp asserts for the C++ implementation).
usage: calibration_digest_vector.py PROTOCOL.md"""
import sys

from calibration_digest_reference import calibration_digest
from protocol_vector import check


def main():
    d = calibration_digest("pmd", 160, 120, 219.8, 219.5, 79.5, 59.5,
                           [-0.1, 0.01, 0.001, -0.002, 0.0],
                           [[1, 0, 0, 1.85], [0, -1, 0, -0.5], [0, 0, -1, 2.85]],
                           0.1, 7.5, 10.0)
    return check(d, sys.argv[1], "example's calibration digest is")


if __name__ == "__main__":
    sys.exit(main())
