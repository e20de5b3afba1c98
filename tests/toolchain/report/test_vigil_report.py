#!/usr/bin/python3
"""Test of toolchain/report/vigil_report.py on generated run folders.

A long run (20,000 cycles, 200 s) with a planted closest approach, one cycle whose reported
distance exceeds the truth, a protective stop and snapshots: the report is written, small
(decimated), self-contained, names the violation, keeps the minimum through decimation and
embeds the closest-approach snapshot unchanged. Malformed inputs (a bad JSON line, a missing key,
a bad number, a missing cycles.jsonl) exit 2 naming file and line.
usage: test_vigil_report.py VIGIL_REPORT WORKDIR"""
import importlib.util
import json
import math
import os
import re
import shutil
import subprocess
import sys


def write_jsonl(path, rows):
    with open(path, "w") as f:
        for r in rows:
            f.write((r if isinstance(r, str) else json.dumps(r)) + "\n")


def truth_at(t):
    return 1.5 + math.cos(t / 20.0)  # 0.5 .. 2.5 m


def make_run(d, n=20000):
    os.makedirs(d, exist_ok=True)
    cycles = []
    for i in range(n):
        t = i * 0.01
        dist = truth_at(t) * 0.8
        state = "protective_stop" if 50 <= t < 52 else "monitoring"
        c = {"cycle": i + 1, "t": t, "capture_t": t - 0.03, "distance_m": dist,
             "distance_at_send_m": dist - 0.05, "no_object": False, "speed_limit": 0.0 if state != "monitoring" else 0.7,
             "state": state, "faults": "", "latency_ms": 30.0, "cycle_us": 800.0 + (i % 7),
             "steps_us": {"intake": 50, "completion": 300, "fusion": 400, "ssm": 20, "send": 30},
             "source": "fused",
             "cameras": [{"id": 1, "level": 3, "state": "ok", "age_ms": 30 + i % 10, "use": "fused",
                          "closest": "unseen" if i % 4 == 0 else "unknown", "rejected": 0, "lost": 0},
                         {"id": 3, "level": 5, "state": "ok", "age_ms": 12 + i % 3, "use": "chosen",
                          "rejected": 0, "lost": 0}]}
        cycles.append(c)
    cycles[12345]["distance_m"] = 0.123  # the planted minimum
    cycles[12345]["distance_at_send_m"] = 0.1
    cycles[777]["distance_at_send_m"] = truth_at(cycles[777]["t"]) + 0.2  # unsafe: above truth
    cycles[5000]["distance_m"] = None
    cycles[5000]["distance_at_send_m"] = None
    write_jsonl(os.path.join(d, "cycles.jsonl"), cycles)
    write_jsonl(os.path.join(d, "truth.jsonl"),
                [{"t": i * 0.005, "min_distance_m": truth_at(i * 0.005)} for i in range(2 * n)])
    cube = [[x, y, z] for x in (0.5, 0.8) for y in (0.5, 0.8) for z in (0.0, 1.7)]
    snaps = []
    for k, (cyc, reason, state) in enumerate(((1, "first", "monitoring"), (5001, "state", "protective_stop"),
                                               (12346, "minimum", "monitoring"), (15001, "every", "monitoring"))):
        c = cycles[cyc - 1]
        snaps.append({"cycle": cyc, "t": c["t"], "reason": reason, "state": state,
                      "distance_m": c["distance_m"], "speed_limit": 0.5, "source": "fused",
                      "line": {"robot": [0, 0, 1], "object": [0.5, 0.5, 1]},
                      "volume": {"min": [-2, -2, 0], "max": [2, 2, 3]},
                      "robot": [{"kind": "capsule", "link": 1, "a": [0, 0, 0], "b": [0, 0, 1.2], "r": 0.2}],
                      "closest": cube, "objects": [cube], "objects_complete": True, "fused_cameras": 2})
    write_jsonl(os.path.join(d, "snapshots.jsonl"), snaps)
    json.dump({"min_true_distance_m": 0.5, "worst_ratio": 0.95}, open(os.path.join(d, "summary.json"), "w"))
    return cycles, snaps


def run(report, d, *extra):
    return subprocess.run([sys.executable, report, d, *extra], capture_output=True, text=True, timeout=120)


def main():
    report, work = sys.argv[1:3]
    shutil.rmtree(work, ignore_errors=True)
    problems = []
    good = os.path.join(work, "good")
    cycles, snaps = make_run(good)
    r = run(report, good)
    page_path = os.path.join(good, "report.html")
    if r.returncode != 0 or not os.path.exists(page_path):
        print(f"report failed: {r.returncode}\n{r.stdout}{r.stderr}")
        return 1
    page = open(page_path).read()
    size = len(page.encode())
    if size > 700_000:
        problems.append(f"report is {size} bytes for 20,000 cycles: not decimated")
    for bad in ("src=", "https://", "<link"):
        if bad in page:
            problems.append(f"report refers to something outside ({bad})")
    if re.search(r"http://(?!www\.w3\.org/2000/svg)", page):
        problems.append("report refers to an http URL")
    if "Reported distance above the truth" not in page or "\n778 " not in page.replace("<pre>", "\n"):
        problems.append("the planted cycle 778 with reported > true is not named")
    if "0.123 m" not in page:
        problems.append("minimum reported distance 0.123 m not in the summary")
    if page.count("<svg") < 4:
        problems.append(f"{page.count('<svg')} SVG plots, expected 4")
    if "var VigilScene" not in page:
        problems.append("the scene code is not inlined")
    # The closest-approach snapshot is embedded unchanged.
    datas = re.findall(r'<script type="application/json" id="snapdata\d+">(.*?)</script>', page)
    cycles_shown = [json.loads(x)["cycle"] for x in datas]
    if 12346 not in cycles_shown or 5001 not in cycles_shown:
        problems.append(f"snapshots shown {cycles_shown}: closest approach 12346 and state change 5001 expected")
    for x in datas:
        s = json.loads(x)
        orig = next(o for o in snaps if o["cycle"] == s["cycle"])
        if s != orig:
            problems.append(f"snapshot {s['cycle']} changed on the way into the page")
    # What limits the distance: 19,999 cycles with a distance (index 5000, unseen, has none),
    # every fourth with camera 1 unseen.
    if not re.search(r"fused group: camera 1 unknown</td><td>15000 \(75 %\)", page) or \
            not re.search(r"fused group: camera 1 unseen</td><td>4999 \(25 %\)", page):
        problems.append("the table of what limits the distance does not count the closest kinds")
    if "closest approach" not in page:
        problems.append("no caption 'closest approach'")
    # Decimation keeps the minimum and maximum of every bucket (so the planted dip survives).
    spec = importlib.util.spec_from_file_location("vigil_report", report)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    pts = [(c["t"], c["distance_m"]) for c in cycles]
    dec = mod.decimate(pts, 1500)
    if len(dec) > 3100:
        problems.append(f"decimate gave {len(dec)} points for a budget of 1500")
    if min(y for _, y in dec if y is not None) != 0.123:
        problems.append("decimation lost the minimum")
    if not any(y is None for _, y in dec):
        problems.append("decimation lost the gap (distance null)")
    if [p[0] for p in dec] != sorted(p[0] for p in dec):
        problems.append("decimated points out of time order")

    # Malformed and missing inputs: exit 2, the message names the file and line.
    def expect_error(name, mutate, pattern):
        d = os.path.join(work, name)
        shutil.copytree(good, d)
        mutate(d)
        r = run(report, d)
        if r.returncode != 2 or not re.search(pattern, r.stderr):
            problems.append(f"{name}: exit {r.returncode}, stderr {r.stderr.strip()!r}, expected /{pattern}/")

    def replace_line(fname, n, text):
        def f(d):
            p = os.path.join(d, fname)
            lines = open(p).read().split("\n")
            lines[n - 1] = text
            open(p, "w").write("\n".join(lines))
        return f

    expect_error("bad_json", replace_line("cycles.jsonl", 7, '{"cycle": 7, "t": 0.06,'),
                 r"cycles\.jsonl:7: not JSON")
    expect_error("missing_key", replace_line("cycles.jsonl", 9, '{"cycle": 9, "t": 0.08, "distance_m": 1}'),
                 r"cycles\.jsonl:9: missing key 'speed_limit'")
    expect_error("bad_number", replace_line("cycles.jsonl", 3,
                                            '{"cycle": 3, "t": 0.02, "distance_m": "far", "speed_limit": 0, "state": "x"}'),
                 r"cycles\.jsonl:3: distance_m: expected a number or null")
    expect_error("bad_truth", replace_line("truth.jsonl", 11, "[1, 2]"), r"truth\.jsonl:11: expected a JSON object")
    expect_error("bad_t", replace_line("truth.jsonl", 4, '{"t": null, "min_distance_m": 1}'),
                 r"truth\.jsonl:4: t: expected a number")
    expect_error("bad_snapshot", replace_line("snapshots.jsonl", 2, "{"), r"snapshots\.jsonl:2: not JSON")
    expect_error("no_cycles", lambda d: os.remove(os.path.join(d, "cycles.jsonl")), r"cycles\.jsonl: missing")
    expect_error("bad_summary", lambda d: open(os.path.join(d, "summary.json"), "w").write("{"),
                 r"summary\.json: not JSON")
    # Optional inputs may be absent.
    d = os.path.join(work, "minimal")
    os.makedirs(d)
    shutil.copy(os.path.join(good, "cycles.jsonl"), d)
    r = run(report, d)
    if r.returncode != 0 or "no truth.jsonl" not in open(os.path.join(d, "report.html")).read():
        problems.append(f"minimal folder (cycles only): exit {r.returncode} {r.stderr}")
    r = run(report, os.path.join(work, "nonexistent"))
    if r.returncode != 2 or "not a directory" not in r.stderr:
        problems.append(f"nonexistent folder: exit {r.returncode} {r.stderr}")
    if problems:
        print("\n".join(problems))
        return 1
    print(f"ok: report {size // 1024} KiB for {len(cycles)} cycles, {len(datas)} snapshots, errors name file:line")
    return 0


if __name__ == "__main__":
    sys.exit(main())
