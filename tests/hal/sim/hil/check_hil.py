#!/usr/bin/python3
"""HIL test: runs vigil-hil on a scenario (with faults) and checks its records independently.

Reads cycles.jsonl (the gateway) and truth.jsonl (the simulator's ground truth at the robot's
actual configuration) with Python's own JSON reader, and the process logs as text. Every test
checks, for every cycle, that the distance the gateway reported never exceeds the true distance
(at t for the distance aged to the send time, at capture_t for the distance at capture); then
the scenario's own claim (--expect):

  approach    the speed limit falls, the robot is brought to a stop while the person is near
              and before the separation is lost, and resumes after the person has left
  camera_kill protective stop within one gateway cycle of the killed camera's frame deadline
  link_cut    vigil-robot-sim stops on its own watchdog (its log says limit_timeout) and the
              robot in the world stops moving
  faults      datagram loss/corruption and level changes: the gateway detects corrupted and
              lost messages, each level change shows in the frames it uses within 1.5 s, and
              no cycle is unsafe
  guarded     with --guard BOX (the scenario copied with that guarded volume, FUSION.md): no
              cycle is unsafe, and no closest object point (fused or level 5) lies inside it

Runs on vigil-hil's default lockstep clock (deterministic, any build), or with --realtime on the
wall clock. Exit status 0 when all checks pass; the failures are printed.
"""
import argparse
import bisect
import json
import math
import os
import re
import shutil
import subprocess
import sys


def load_jsonl(path):
    out = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if line:
                try:
                    out.append(json.loads(line))
                except json.JSONDecodeError as e:
                    # The last line may be cut if a process was killed while writing it.
                    print(f"warning: {path}:{n}: {e}")
    return out


class Truth:
    """The true minimum distance as sampled by the simulator, read conservatively: the smallest
    sample within `slack` seconds of t."""

    def __init__(self, rows):
        self.t = [r["t"] for r in rows]
        self.d = [r["min_distance_m"] if r["min_distance_m"] is not None else math.inf
                  for r in rows]
        self.q = [r["q"] for r in rows]

    def at(self, t, slack=0.011):
        lo = bisect.bisect_left(self.t, t - slack)
        hi = bisect.bisect_right(self.t, t + slack)
        if lo >= hi or t < self.t[0] or t > self.t[-1]:
            return None
        return min(self.d[lo:hi])

    def joint_speed(self, t0, t1):
        """Largest joint speed (rad/s) between t0 and t1."""
        lo = bisect.bisect_left(self.t, t0)
        hi = bisect.bisect_right(self.t, t1)
        v = 0.0
        for i in range(max(lo, 1), hi):
            dt = self.t[i] - self.t[i - 1]
            if dt <= 0:
                continue
            v = max(v, max(abs(a - b) for a, b in zip(self.q[i], self.q[i - 1])) / dt)
        return v


def check_never_above_truth(cycles, truth, fails):
    checked = 0
    for c in cycles:
        if c["t"] < 0:
            continue
        d_send = c.get("distance_at_send_m")
        if d_send is not None:
            d_true = truth.at(c["t"])
            if d_true is not None:
                checked += 1
                if d_send > d_true:
                    fails.append(f"cycle {c['cycle']} t={c['t']:.3f}: reported {d_send:.3f} m "
                                 f"at send > true {d_true:.3f} m")
        d_cap = c.get("distance_m")
        if d_cap is not None and c.get("capture_t") is not None:
            d_true = truth.at(c["capture_t"])
            if d_true is not None and d_cap > d_true:
                fails.append(f"cycle {c['cycle']} capture_t={c['capture_t']:.3f}: reported "
                             f"{d_cap:.3f} m > true {d_true:.3f} m")
    print(f"checked {checked} cycles with a distance against the truth")
    return checked


KINDS = {"unknown", "unseen", "robot_shadow", None}


def check_closest_kinds(cycles, fails):
    """Every camera says what it has at the closest point: in a fused cycle with a distance the
    closest tuple has one piece per camera, or (search budget exhausted) a partial tuple of the
    first cameras searched, so at least one fused camera names a kind."""
    counts = {}
    for c in cycles:
        fused = [k for k in c["cameras"] if k["use"] == "fused"]
        for k in c["cameras"]:
            if k.get("closest", "missing") not in KINDS:
                fails.append(f"cycle {c['cycle']}: camera {k['id']} closest {k.get('closest')!r}")
        if c["source"] == "fused" and c["distance_m"] is not None:
            if fused and all(k["closest"] is None for k in fused):
                fails.append(f"cycle {c['cycle']}: no fused camera names its closest piece")
            key = " + ".join(f"{k['id']}:{k['closest']}" for k in fused)
            counts[key] = counts.get(key, 0) + 1
    for key, n in sorted(counts.items(), key=lambda kv: -kv[1])[:5]:
        print(f"closest fused tuple {key}: {n} cycles")


def check_approach(cycles, truth, fails):
    run = [c for c in cycles if c["t"] >= 0]
    moving = [c for c in run if c["speed_limit"] > 0]
    if not moving:
        fails.append("the robot was never allowed to move")
        return
    i_min = min(range(len(truth.d)), key=lambda i: truth.d[i])
    t_min, d_min = truth.t[i_min], truth.d[i_min]
    print(f"minimum true distance {d_min:.3f} m at t={t_min:.2f} s")
    # The speed limit fell: some cycle before the closest approach sent less than it had.
    first_move = moving[0]["t"]
    before = [c for c in run if first_move <= c["t"] <= t_min]
    if not any(c["speed_limit"] < 0.5 for c in before):
        fails.append("the speed limit did not fall while the person approached")
    # The robot stood still at the closest approach (stopped before the separation was lost),
    # and it never touched the person.
    v = truth.joint_speed(t_min - 0.2, t_min + 0.2)
    print(f"robot joint speed around the closest approach: {v:.4f} rad/s")
    if v > 0.02:
        fails.append(f"the robot was still moving ({v:.3f} rad/s) at the closest approach")
    if d_min <= 0.2:
        fails.append(f"the separation was lost: true distance {d_min:.3f} m <= 0.2 m")
    # It resumed after the person left.
    after = [c for c in run if c["t"] > t_min + 1.0 and c["speed_limit"] > 0]
    if not after:
        fails.append("the robot did not resume after the person left")
    else:
        resumed = after[0]["t"]
        v_after = truth.joint_speed(resumed, truth.t[-1])
        print(f"resumed at t={resumed:.2f} s, joint speed after {v_after:.3f} rad/s")
        if v_after < 0.01:
            fails.append("the speed limit rose again but the robot did not move")


def check_camera_kill(cycles, index, kill_t, fps, silence_periods, cycle_s, fails):
    # The gateway's deadline: the last frame before the kill was captured at most one frame
    # period before it; the camera is silent silence_periods periods after that frame. One
    # gateway cycle later the limit must be zero, and stay zero.
    deadline = kill_t + silence_periods / fps
    bound = deadline + cycle_s + 0.005
    late = [c for c in cycles if c["t"] >= bound]
    if not late:
        fails.append("the run ended before the killed camera's deadline")
        return
    bad = [c for c in late if c["speed_limit"] > 0 or c["state"] != "protective_stop"]
    if bad:
        c = bad[0]
        fails.append(f"t={c['t']:.3f}: {len(bad)} cycles after the deadline {deadline:.3f} s + "
                     f"one cycle were not a protective stop (first: {c['state']}, limit "
                     f"{c['speed_limit']})")
    first = next((c for c in cycles if c["t"] >= kill_t and c["state"] == "protective_stop"),
                 None)
    if first is not None:
        print(f"killed at {kill_t:.3f} s, deadline <= {deadline:.3f} s, protective stop from "
              f"t={first['t']:.3f} s, camera state then "
              f"{first['cameras'][index]['state']}")
    # Its own gateway age must show the deadline passed by then.
    c = late[0]
    if c["cameras"][index]["age_ms"] < silence_periods / fps * 1000.0 - 1e-6 and \
            c["cameras"][index]["state"] == "ok":
        fails.append(f"t={c['t']:.3f}: the killed camera still counted as fresh")


def check_link_cut(out, cut_t, truth, fails):
    log = open(os.path.join(out, "robot-sim.log")).read()
    m = re.search(r"^t=[0-9.]+ state mode=protective_stop reason=limit_timeout watchdog=expired",
                  log, re.M)
    if not m:
        fails.append("robot-sim.log has no watchdog stop (mode=protective_stop "
                     "reason=limit_timeout watchdog=expired)")
    else:
        print("robot-sim.log: " + m.group(0))
    v = truth.joint_speed(cut_t + 1.0, truth.t[-1])
    print(f"robot joint speed from 1 s after the cut: {v:.4f} rad/s")
    if v > 1e-6:
        fails.append(f"the robot kept moving after the link was cut ({v:.4f} rad/s)")


def scenario_with_guard(scenario, box, out):
    """A copy of scenario in out with one guarded volume (hal/sim/SCENARIO.md) and its URDF path
    made absolute; the file's own guards, if any, are an error (the check knows only BOX)."""
    text = open(scenario).read()
    if re.search(r"^guarded_volumes:", text, re.M):
        raise SystemExit(f"{scenario}: already has guarded_volumes")
    here = os.path.dirname(os.path.abspath(scenario))
    text, n = re.subn(r"^(\s*urdf:\s*)(\S+)",
                      lambda m: m.group(1) + os.path.normpath(os.path.join(here, m.group(2))),
                      text, count=1, flags=re.M)
    if n != 1 or "\ncameras:" not in text:
        raise SystemExit(f"{scenario}: no robot urdf or cameras to copy")
    lo, hi = ", ".join(map(str, box[:3])), ", ".join(map(str, box[3:]))
    text = text.replace("\ncameras:", f"\nguarded_volumes:\n  - {{min: [{lo}], max: [{hi}]}}\n\n"
                        "cameras:", 1)
    path = os.path.join(out, "scenario_guarded.yaml")
    os.makedirs(out, exist_ok=True)
    open(path, "w").write(text)
    return path


def check_guarded(cycles, box, fails, tol=1e-3):
    """The fusion counts an unknown piece only by its part outside the guard, and so does a
    level-5 camera (vigil-cam reads the guard from the same scenario), so the closest object
    point is never inside it. Counted: how often it lies on the guard's surface, where the guard
    held the distance."""
    lo, hi = box[:3], box[3:]
    checked = on_surface = 0
    for c in cycles:
        p = c.get("object_point")
        if c["t"] < 0 or c["source"] not in ("fused", "level5") or c["distance_m"] is None \
                or p is None:
            continue
        checked += 1
        depth = min(min(p[i] - lo[i], hi[i] - p[i]) for i in range(3))
        if depth > tol:
            fails.append(f"cycle {c['cycle']} t={c['t']:.3f}: closest object point {p} is "
                         f"{depth:.3f} m inside the guard")
        elif depth > -0.01:
            on_surface += 1
    print(f"guard {box}: {checked} cycles checked, closest point on its surface in "
          f"{on_surface}")
    if checked < 50:
        fails.append(f"only {checked} cycles with a closest point to check")


def check_faults(cycles, faults_text, camera_ids, fails):
    # Each level change of the fault file shows in the frames the gateway uses within 1.5 s.
    changes = [(m[0], float(m[1]), int(m[2])) for m in re.findall(
        r"\{camera: (\S+), at_s: ([0-9.]+), level: (\d)\}", faults_text)]
    for cam, at, level in changes:
        i = camera_ids.index(cam)
        seen = next((c for c in cycles if at < c["t"] <= at + 1.5 and
                     c["cameras"][i]["level"] == level), None)
        if seen is None:
            fails.append(f"{cam}: level {level} asked at {at} s not in use by {at + 1.5} s")
        else:
            print(f"{cam}: level {level} asked at {at} s, frames at that level from "
                  f"t={seen['t']:.3f} s")
    last = cycles[-1]
    rejected = sum(c["rejected"] for c in last["cameras"])
    lost = sum(c["lost"] for c in last["cameras"])
    print(f"gateway: {rejected} messages rejected, {lost} lost")
    if rejected == 0:
        fails.append("the gateway rejected no message although 1% were corrupted")
    if lost == 0:
        fails.append("the gateway saw no message lost although 1% were dropped")
    # For information: a frame spans many datagrams, so 1% datagram loss invalidates far more
    # frames; the fail-safe then stops (safe) and recovers after recovery_s.
    run = [c for c in cycles if c["t"] >= 0]
    monitoring = sum(1 for c in run if c["state"] == "monitoring")
    print(f"monitoring in {monitoring} of {len(run)} cycles")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--hil", required=True)
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--faults")
    ap.add_argument("--expect", required=True,
                    choices=["approach", "camera_kill", "link_cut", "faults", "guarded"])
    ap.add_argument("--camera", help="the killed camera (camera_kill)")
    ap.add_argument("--at", type=float, help="the fault's time (camera_kill, link_cut)")
    ap.add_argument("--guard", help="XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX: run the scenario with this "
                    "guarded volume (guarded)")
    ap.add_argument("--realtime", action="store_true",
                    help="run on the wall clock (default: vigil-hil's lockstep clock)")
    ap.add_argument("--startup", help="vigil-hil --startup (default: 20 with --realtime, "
                    "vigil-hil's own default in lockstep)")
    args = ap.parse_args()

    shutil.rmtree(args.out, ignore_errors=True)
    guard = None
    if args.expect == "guarded":
        guard = [float(v) for v in (args.guard or "").split(",") if v]
        if len(guard) != 6 or any(guard[i] >= guard[i + 3] for i in range(3)):
            ap.error("--expect guarded needs --guard XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX with max > min")
        args.scenario = scenario_with_guard(args.scenario, guard, args.out + "-scenario")
    cmd = [args.hil, "--scenario", args.scenario, "--out", args.out]
    if args.realtime:
        cmd += ["--realtime", "--startup", args.startup or "20"]
    elif args.startup:
        cmd += ["--startup", args.startup]
    if args.faults:
        cmd += ["--faults", args.faults]
    print(" ".join(cmd), flush=True)
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    print(r.stdout)
    fails = []
    if r.returncode != 0:
        fails.append(f"vigil-hil exited with {r.returncode}")
    cycles = load_jsonl(os.path.join(args.out, "cycles.jsonl"))
    truth = Truth(load_jsonl(os.path.join(args.out, "truth.jsonl")))
    if not cycles or not truth.t:
        fails.append("no cycles or no truth written")
    else:
        if check_never_above_truth(cycles, truth, fails) == 0:
            fails.append("no cycle had a distance to check")
        check_closest_kinds(cycles, fails)
        if args.expect == "approach":
            check_approach(cycles, truth, fails)
        elif args.expect == "camera_kill":
            ids = [c["id"] for c in cycles[-1]["cameras"]]
            cams = re.findall(r"id: (\S+), type: (\w+),.*fps: ([0-9.]+)",
                              open(args.scenario).read())
            index = [c[0] for c in cams].index(args.camera)
            fps = float(cams[index][2])
            print(f"camera {args.camera}: index {index}, node {ids[index]}, {fps} fps")
            check_camera_kill(cycles, index, args.at, fps, 2.0, 0.01, fails)
        elif args.expect == "link_cut":
            check_link_cut(args.out, args.at, truth, fails)
        elif args.expect == "guarded":
            check_guarded(cycles, guard, fails)
        else:
            cams = re.findall(r"id: (\S+), type:", open(args.scenario).read())
            check_faults(cycles, open(args.faults).read(), cams, fails)
    for f in fails[:20]:
        print("FAIL: " + f)
    if len(fails) > 20:
        print(f"... and {len(fails) - 20} more")
    print("PASS" if not fails else f"{len(fails)} failures")
    return 0 if not fails else 1


if __name__ == "__main__":
    sys.exit(main())
