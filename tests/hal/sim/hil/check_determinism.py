#!/usr/bin/python3
"""HIL test: two lockstep runs of one scenario give the same records.

Runs vigil-hil twice (the default lockstep clock) into two folders and compares, line by line,
cycles.jsonl (the gateway) and truth.jsonl (the simulator's ground truth) with Python's own JSON
reader. Fields that are wall-clock measurements are left out of the comparison (--ignore,
default: cycle_us and steps_us, the gateway's cycle and step timings); everything else must be
equal: t, capture_t, distance_m, speed_limit, state, faults, the camera statuses and counters,
the robot's joint states. Exit status 0 when both runs completed and agree; the first
differences are printed.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys


def load(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def strip(value, ignore):
    if isinstance(value, dict):
        return {k: strip(v, ignore) for k, v in value.items() if k not in ignore}
    if isinstance(value, list):
        return [strip(v, ignore) for v in value]
    return value


def diff(a, b, where, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{where}.{k}: only in run {'1' if k in a else '2'}")
            else:
                diff(a[k], b[k], f"{where}.{k}", out)
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            diff(x, y, f"{where}[{i}]", out)
    elif a != b:
        out.append(f"{where}: {a!r} != {b!r}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--hil", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--ignore", default="cycle_us,steps_us")
    ap.add_argument("args", nargs=argparse.REMAINDER, help="-- arguments of vigil-hil")
    a = ap.parse_args()
    extra = a.args[1:] if a.args[:1] == ["--"] else a.args
    ignore = set(a.ignore.split(",")) if a.ignore else set()
    runs = []
    for k in (1, 2):
        out = os.path.join(a.out, f"run{k}")
        shutil.rmtree(out, ignore_errors=True)
        cmd = [a.hil, "--out", out] + extra
        print("$", " ".join(cmd), flush=True)
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        print(r.stdout[-3000:])
        if r.returncode != 0:
            print(f"FAIL: run {k} exited with {r.returncode}")
            return 1
        runs.append(out)
    failures = []
    for name in ("cycles.jsonl", "truth.jsonl"):
        one = load(os.path.join(runs[0], name))
        two = load(os.path.join(runs[1], name))
        if not one:
            failures.append(f"{name}: empty")
            continue
        if len(one) != len(two):
            failures.append(f"{name}: {len(one)} lines in run 1, {len(two)} in run 2")
        for n, (x, y) in enumerate(zip(one, two), 1):
            out = []
            diff(strip(x, ignore), strip(y, ignore), f"{name}:{n}", out)
            failures += out
            if len(failures) > 20:
                break
        print(f"{name}: {len(one)} and {len(two)} lines compared")
    for f in failures[:20]:
        print("FAIL:", f)
    if failures:
        return 1
    print("PASS: the two lockstep runs agree")
    return 0


if __name__ == "__main__":
    sys.exit(main())
