#!/usr/bin/python3
"""Black-box and headless-browser test of vigil-gateway's live web view (gateway/web/WEB.md).

Runs the real processes on loopback: vigil-gateway (--web 127.0.0.1:0, --cycles-jsonl,
--snapshots-jsonl), a vigil-cam camera (pmd1) of the demo scenario on the sim HAL (level 3, so the
gateway fuses and draws its objects) and vigil-robot-sim as the controller over a socketpair.
Then, while it runs:
  1. HTTP from a raw socket, written from RFC 9112 (no project code): GET / is one self-contained
     page; /state.json parses and its cycle is one of cycles.jsonl with the same values; malformed
     (400), unknown path (404), POST (405), oversized head (431); a client that connects and sends
     nothing does not stop the gateway from cycling and serving others.
  2. Headless Chromium loads the page (--dump-dom after its scripts ran): the distance shown
     (#distance data-cycle/data-value and its text) equals distance_m of that cycle in
     cycles.jsonl. A screenshot is saved as WORKDIR/web_view.png and must show the scene's
     colours (robot orange, objects blue) - checked with OpenCV, independent of the page's code.
usage: web_live.py GATEWAY CAM ROBOT_SIM SOURCE_DIR WORKDIR
Exit 0 pass, 1 fail, 77 skip (no chromium: the HTTP part still ran and passed)."""
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

SKIP = 77


def logged_cycle(path, cycle, wait_s=10.0):
    """The cycles.jsonl record of `cycle`, waiting for the gateway to write it (a loaded machine
    may serve a cycle's state before its log line is written); None when it never appears."""
    deadline = time.monotonic() + wait_s
    while True:
        c = read_cycles(path).get(cycle)
        if c is not None or time.monotonic() > deadline:
            return c
        time.sleep(0.1)


def http(port, raw, timeout=5.0):
    """Sends raw bytes, returns (status, headers text, body bytes) of the answer."""
    s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    try:
        s.sendall(raw)
    except OSError:
        pass  # the server may close early (oversized head)
    data = b""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            chunk = s.recv(65536)
        except (ConnectionResetError, socket.timeout):
            break
        if not chunk:
            break
        data += chunk
    s.close()
    head, _, body = data.partition(b"\r\n\r\n")
    m = re.match(rb"HTTP/1\.1 (\d{3}) ", head)
    return (int(m.group(1)) if m else -1), head.decode("latin-1"), body


def run_browser(args, what, timeout_s=60, attempts=3):
    """Runs one headless Chromium command; (stdout, stderr), or None when every attempt hung.
    Chromium under load now and then never finishes a --virtual-time-budget run (seen once in CI,
    a screenshot hanging for 120 s while the same page's --dump-dom had just worked): the whole
    process group is killed and the run retried, each attempt named in the output."""
    for attempt in range(1, attempts + 1):
        p = subprocess.Popen(args(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             start_new_session=True)
        try:
            return p.communicate(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.communicate()
            print(f"note: chromium {what}: no result within {timeout_s} s (attempt {attempt} of {attempts})")
    return None


def read_cycles(path):
    out = {}
    with open(path) as f:
        for line in f:
            if line.endswith("\n"):
                c = json.loads(line)
                out[c["cycle"]] = c
    return out


def main():
    gw, cam, robot_sim, src, work = sys.argv[1:6]
    os.makedirs(work, exist_ok=True)
    scenario = os.path.join(src, "hal/sim/scenarios/demo.yaml")
    cfg_dir = os.path.join(src, "tests/gateway/service/configs")
    cfg = open(os.path.join(cfg_dir, "gateway.yaml")).read()
    cfg = cfg.replace("../../../../", src + "/").replace("cameras/", cfg_dir + "/cameras/")
    # One PMD camera at level 3 (the gateway fuses and draws its objects); a debug build on a
    # loaded machine keeps no 30 fps colour camera's pace, and may be late: silence is tolerated
    # longer than in production (the test is about the view, not the fail-safe).
    cfg = cfg.replace("  - {file: " + cfg_dir + "/cameras/pmd1.yaml, level: 5}\n",
                      "  - {file: " + cfg_dir + "/cameras/pmd1.yaml, level: 3}\n")
    cfg = cfg.replace("  - {file: " + cfg_dir + "/cameras/col1.yaml}\n", "")
    cfg = cfg.replace("camera_silence_periods: 2", "camera_silence_periods: 20")
    # The scene is served only with a third of the cycle to spare (WEB.md): a debug gateway under
    # a parallel test load overran every 10 ms cycle and never sent one (CI, 13 Dec). 100 ms
    # cycles leave it the time; the speed-limit cadence is not what this test is about.
    cfg = cfg.replace("cycle_s: 0.01\n", "cycle_s: 0.1\n")
    cfg = re.sub(r"controller:\n(  .*\n)+", "controller:\n  transport: socketcan\n  device: test-can\n", cfg)
    # A guarded pedestal round the base (FUSION.md): the view must draw it (green). The camera
    # file declares it too (the gateway refuses a camera whose workcell is not its own): a copy
    # with its URDF path made absolute.
    guard = "  guarded_volumes:\n    - {min: [-0.8, -0.8, 0], max: [0.8, 0.8, 0.5]}\n"
    cfg = cfg.replace("camera_board:", guard + "camera_board:", 1)
    cam_text = open(os.path.join(cfg_dir, "cameras", "pmd1.yaml")).read()
    cam_text = cam_text.replace('robot_urdf: "../../../../../', 'robot_urdf: "' + src + "/")
    assert 'robot_urdf: "' + src in cam_text and cam_text.endswith("\n"), cam_text
    cam_copy = os.path.join(work, "pmd1.yaml")
    open(cam_copy, "w").write(cam_text + guard)
    cfg = cfg.replace(cfg_dir + "/cameras/pmd1.yaml", cam_copy)
    assert "level: 3}" in cfg and "col1" not in cfg and "transport: socketcan" in cfg, cfg
    assert "guarded_volumes:" in cfg, cfg
    assert "cycle_s: 0.1\n" in cfg, cfg
    path = os.path.join(work, "gateway.yaml")
    open(path, "w").write(cfg)
    cycles_path = os.path.join(work, "cycles.jsonl")
    snaps_path = os.path.join(work, "snapshots.jsonl")
    a, b = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
    procs = []
    problems = []
    chromium_path = shutil.which("chromium") or shutil.which("chromium-browser")
    profiles = []

    def profile():
        # A fresh profile per browser run: a second run on a profile still held by the last
        # one would hand its work to that one and exit without doing it.
        profiles.append(tempfile.mkdtemp(prefix="chromium-", dir=work))
        return f"--user-data-dir={profiles[-1]}"

    def stop_all():
        for p in procs:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()

    try:
        # stdbuf: the gateway's log reaches a pipe only at exit otherwise (stdio block buffering).
        # stdbuf works by LD_PRELOAD; under AddressSanitizer that library then comes before the
        # ASan runtime, which ASan refuses unless told the order does not matter here.
        env = dict(os.environ)
        env["ASAN_OPTIONS"] = ":".join(o for o in (env.get("ASAN_OPTIONS", ""),
                                                   "verify_asan_link_order=0") if o)
        g = subprocess.Popen(["stdbuf", "-oL", gw, "--config", path, "--can-fd", str(a.fileno()), "--web", "127.0.0.1:0",
                              "--cycles-jsonl", cycles_path, "--snapshots-jsonl", snaps_path,
                              "--snapshot-every", "50", "--duration", "600"],
                             pass_fds=[a.fileno()], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                             text=True, env=env)
        procs.append(g)
        a.close()
        # Its log through a pipe (a file would be block-buffered), copied to WORKDIR/gateway.log.
        log = os.path.join(work, "gateway.log")
        lines = []

        def copy_log():
            with open(log, "w") as f:
                for line in g.stdout:
                    lines.append(line)
                    f.write(line)
                    f.flush()
        threading.Thread(target=copy_log, daemon=True).start()
        port = web_port = None
        for _ in range(3000):  # a debug build under load takes a while to start
            text = "".join(lines)
            m1 = re.search(r"listen_port=(\d+)", text)
            m2 = re.search(r"event=web url=http://127\.0\.0\.1:(\d+)/", text)
            if m1 and m2:
                port, web_port = int(m1.group(1)), int(m2.group(1))
                break
            if g.poll() is not None:
                break
            time.sleep(0.05)
        if web_port is None:
            print("gateway did not start its web view:\n" + "".join(lines)[-2000:])
            return 1
        procs.append(subprocess.Popen([robot_sim, "--scenario", scenario, "--can-fd", str(b.fileno())],
                                      pass_fds=[b.fileno()],
                                      stdout=open(os.path.join(work, "robot.log"), "w"),
                                      stderr=subprocess.STDOUT))
        b.close()
        board = os.path.join(src, "boards/sim-host/board.yaml")
        for cid, node in (("pmd1", 1),):
            procs.append(subprocess.Popen(
                [cam, "--board", board, "--scenario", scenario, "--camera-id", cid, "--gateway",
                 f"127.0.0.1:{port}", "--level", "3", "--node-id", str(node)],
                stdout=open(os.path.join(work, f"cam_{cid}.log"), "w"), stderr=subprocess.STDOUT))
        # Wait for cycles with a distance (cameras learning, then the person walking in).
        deadline = time.monotonic() + 90
        have = 0
        while time.monotonic() < deadline:
            time.sleep(0.5)
            if os.path.exists(cycles_path):
                have = sum(1 for c in read_cycles(cycles_path).values() if c["distance_m"] is not None)
            if have >= 10:
                break
            if any(p.poll() is not None for p in procs):
                break
        if have == 0:
            problems.append("no cycle with a distance within 90 s")

        # 1. HTTP, black box.
        st, head, body = http(web_port, b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
        if st != 200 or b"<canvas" not in body or b"http://" in body.replace(b"http://www.w3.org", b""):
            problems.append(f"GET /: {st}, {len(body)} bytes, self-contained page expected")
        if f"Content-Length: {len(body)}\r" not in head:
            problems.append(f"GET /: Content-Length does not match the body ({len(body)})")
        stuck = socket.create_connection(("127.0.0.1", web_port))  # sends nothing
        n_before = len(read_cycles(cycles_path))
        st, _, body = http(web_port, b"GET /state.json HTTP/1.1\r\nHost: x\r\n\r\n")
        try:
            state = json.loads(body)
            c = state["cycle"]
            logged = logged_cycle(cycles_path, c["cycle"])
            if logged != c:
                problems.append(f"state.json cycle {c['cycle']} differs from cycles.jsonl: {c} vs {logged}")
            # The scene comes only when the gateway had time to spare (else null): ask again.
            for _ in range(20):
                if state["scene"] is not None:
                    break
                time.sleep(0.1)
                state = json.loads(http(web_port, b"GET /state.json HTTP/1.1\r\nHost: x\r\n\r\n")[2])
            if state["scene"] is None:
                print("note: no scene in 21 answers of /state.json (the gateway had no time to spare)")
            else:
                for k in ("robot", "objects", "line", "volume", "guards", "objects_complete"):
                    if k not in state["scene"]:
                        problems.append(f"state.json scene lacks {k}")
                if len(state["scene"].get("guards", [])) != 1:
                    problems.append(f"state.json scene guards: {state['scene'].get('guards')}, want 1 box")
        except (ValueError, KeyError, TypeError) as e:
            problems.append(f"/state.json: {st}: {e}: {body[:200]!r}")
        for raw, want in ((b"GET / HTTP/1.1\r\n\r\n", 400), (b"NONSENSE\r\n\r\n", 400),
                          (b"GET /etc/passwd HTTP/1.1\r\nHost: x\r\n\r\n", 404),
                          (b"POST /state.json HTTP/1.1\r\nHost: x\r\n\r\n", 405),
                          (b"GET / HTTP/1.1\r\nHost: x\r\nX: " + b"a" * 20000 + b"\r\n\r\n", 431)):
            st, _, _ = http(web_port, raw)
            if st != want:
                problems.append(f"{raw[:40]!r}...: status {st}, expected {want}")
        # A loaded debug build may take a second or more per cycle: wait up to 15 s for one more.
        n_after = n_before
        for _ in range(150):
            time.sleep(0.1)
            n_after = len(read_cycles(cycles_path))
            if n_after > n_before:
                break
        # A gateway blocked on the silent client would not cycle at all (it never sends).
        if n_after <= n_before:
            problems.append(f"the gateway stalled while a client sent nothing: {n_before} -> {n_after} cycles")
        stuck.close()

        # 2. Headless Chromium.
        chromium = chromium_path
        if chromium is None:
            print("chromium not found: browser part skipped; HTTP part: " + ("; ".join(problems) or "ok"))
            return 1 if problems else SKIP
        url = f"http://127.0.0.1:{web_port}/"
        if g.poll() is not None:
            problems.append(f"the gateway exited early ({g.returncode})")
        common = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                  "--disable-extensions", "--disable-dev-shm-usage",
                  "--window-size=1280,900", "--virtual-time-budget=4000"]
        # Up to 4 loads, until the page shows a distance (a loaded debug build is often in stop).
        for attempt in range(4):
            ran = run_browser(lambda: common + [profile(), "--dump-dom", url], "--dump-dom")
            dom_out, dom_err = ran if ran is not None else ("", "chromium --dump-dom hung every time")
            m = re.search(r'id="distance" data-cycle="\d+" data-value="([^"]*)"', dom_out)
            if m and m.group(1) != "null":
                break
        m = re.search(r'<span class="big" id="distance" data-cycle="(\d+)" data-value="([^"]*)">([^<]*)</span>',
                      dom_out)
        if not m:
            problems.append("no #distance with a cycle in the page's DOM: " + dom_out[:300] + dom_err[-500:])
        else:
            cyc, value, text = int(m.group(1)), m.group(2), m.group(3)
            logged = logged_cycle(cycles_path, cyc)
            if logged is None:
                problems.append(f"the page shows cycle {cyc}, absent from cycles.jsonl")
            else:
                want = logged["distance_m"]
                if want is None:
                    if value != "null":
                        problems.append(f"cycle {cyc}: page shows {value}, cycles.jsonl null")
                else:
                    if abs(float(value) - want) > 1e-9:
                        problems.append(f"cycle {cyc}: page value {value}, cycles.jsonl {want}")
                    if text.strip() != f"{want:.3f} m":
                        problems.append(f"cycle {cyc}: page text '{text}', expected '{want:.3f} m'")
                print(f"page shows cycle {cyc}: distance {text!r} (cycles.jsonl: {want})")
            open(os.path.join(work, "web_view_dom.html"), "w").write(dom_out)
        shot = os.path.join(work, "web_view.png")
        # Up to 3 screenshots: the page keeps the last scene it was served, and a loaded gateway
        # may serve none within one load's virtual-time budget (WEB.md); each attempt is named.
        shot_problems = ["no screenshot attempt"]
        for attempt in range(1, 4):
            shot_problems = []
            if os.path.exists(shot):
                os.remove(shot)
            if run_browser(lambda: common + [profile(), f"--screenshot={shot}", url], "--screenshot") is None:
                shot_problems.append("chromium --screenshot hung on every attempt")
            elif not os.path.exists(shot):
                shot_problems.append("no screenshot written")
            else:
                import cv2
                import numpy as np
                img = cv2.imread(shot)
                if img is None:
                    shot_problems.append("screenshot is not an image")
                else:
                    bgr = img.astype(int)

                    def count(b_, g_, r_, tol=60, part=None):
                        px = bgr if part is None else part
                        return int(np.sum(np.all(np.abs(px - [b_, g_, r_]) < tol, axis=2)))
                    orange, blue = count(20, 140, 240), count(220, 90, 40, 80)
                    # The guard's fill, rgba(60,150,70,0.18) over the canvas background
                    # #f7f7f4, in the 3D canvas only (top left, 640x480 below the header; the
                    # state text, plot and camera table are green too). 1000-1400 px here; 260
                    # without the guard drawn (other colours that come close).
                    green = count(213, 230, 213, 10, bgr[75:560, 0:660])
                    print(f"screenshot {attempt} {shot}: {img.shape[1]}x{img.shape[0]}, "
                          f"orange px {orange}, blue px {blue}, green px {green}")
                    if green < 600:
                        shot_problems.append(f"screenshot shows no guarded volume (green pixels {green})")
                    if orange < 200:
                        shot_problems.append(f"screenshot shows no robot (orange pixels {orange})")
                    if blue < 200:
                        shot_problems.append(f"screenshot shows no fused objects / plot (blue pixels {blue})")
            if not shot_problems:
                break
            print(f"note: screenshot attempt {attempt}: " + "; ".join(shot_problems))
        problems.extend(shot_problems)
    finally:
        stop_all()
    snaps = [json.loads(x) for x in open(snaps_path)] if os.path.exists(snaps_path) else []
    if not snaps:
        problems.append("snapshots.jsonl empty")
    if g.returncode != 0:
        problems.append(f"gateway exit status {g.returncode}")
    # The run's HTML report from the same files (real snapshots), and its screenshot.
    report = os.path.join(src, "toolchain/report/vigil_report.py")
    r = subprocess.run([sys.executable, report, work], capture_output=True, text=True, timeout=120)
    if r.returncode != 0:
        problems.append(f"vigil_report.py on the live run: exit {r.returncode}: {r.stderr[-500:]}")
    elif chromium_path:
        # Only an illustration for a person (nothing is checked on it): a hang is noted, not failed.
        run_browser(lambda: [chromium_path, "--headless", "--no-sandbox", "--disable-gpu",
                             profile(), "--window-size=1280,2400",
                             "--virtual-time-budget=2000", f"--screenshot={work}/report.png",
                             "file://" + os.path.join(work, "report.html")], "report screenshot")
    for p in profiles:
        shutil.rmtree(p, ignore_errors=True)
    if problems:
        print("\n".join(problems))
        print(open(log).read()[-1500:])
        return 1
    print(f"ok: web view served, page distance equals cycles.jsonl, {len(snaps)} snapshots, "
          f"screenshot {os.path.join(work, 'web_view.png')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
