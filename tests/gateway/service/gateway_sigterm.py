#!/usr/bin/env python3
"""Black-box test of vigil-gateway's controller side and shutdown, written from
shared/controller/CONTROLLER_LINK.md (CRC-8/SAE-J1850 computed here, no project code): the gateway
runs with an SLCAN pty as its controller link; without cameras or joint states it must stay in
protective stop and send SpeedLimit frames (CAN id 0x100) every cycle with override 0, each with
a correct CRC and an alive counter that steps by one; on SIGTERM it must send a last frame with
override 0 and reason Shutdown (6), log event=stop and exit 0.
usage: gateway_sigterm.py VIGIL_GATEWAY CONFIG_TEMPLATE WORKDIR"""
import json
import os
import pty
import select
import signal
import subprocess
import sys
import time
import tty


def crc8_j1850(data):
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def frames(text):
    out = []
    for line in text.split("\r"):
        if line.startswith("t100") and len(line) == 5 + 16:
            out.append(bytes.fromhex(line[5:]))
    return out


def main():
    gw, template, work = sys.argv[1:4]
    os.makedirs(work, exist_ok=True)
    src_dir = os.path.dirname(os.path.abspath(template))
    cfg = open(template).read()
    # Paths of the template are relative to its folder: make them absolute for the copy.
    cfg = cfg.replace("../../../../", os.path.normpath(os.path.join(src_dir, "../../../..")) + "/")
    cfg = cfg.replace("cameras/", os.path.join(src_dir, "cameras") + "/")
    cfg = cfg.replace("candump: can.log", "candump: " + os.path.join(work, "can.log"))
    path = os.path.join(work, "gateway.yaml")
    open(path, "w").write(cfg)
    assert crc8_j1850(b"123456789") == 0x4B
    master, slave = pty.openpty()
    tty.setraw(slave)
    jsonl = os.path.join(work, "cycles.jsonl")
    proc = subprocess.Popen([gw, "--config", path, "--can-fd", str(slave), "--cycles-jsonl", jsonl],
                            pass_fds=[slave],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    os.close(slave)
    data = b""
    deadline = time.monotonic() + 30
    sent_term = False
    while time.monotonic() < deadline:
        r, _, _ = select.select([master], [], [], 0.05)
        if r:
            try:
                chunk = os.read(master, 65536)
            except OSError:
                break
            if not chunk:
                break
            data += chunk
        if not sent_term and len(frames(data.decode("ascii", "replace"))) >= 50:
            proc.send_signal(signal.SIGTERM)
            sent_term = True
        if sent_term and proc.poll() is not None:
            # Drain what is left.
            while select.select([master], [], [], 0.2)[0]:
                try:
                    chunk = os.read(master, 65536)
                except OSError:
                    break
                if not chunk:
                    break
                data += chunk
            break
    out = proc.communicate(timeout=10)[0]
    problems = []
    fs = frames(data.decode("ascii", "replace"))
    if not sent_term:
        problems.append(f"only {len(fs)} SpeedLimit frames in 30 s; bytes: {data[:200]!r}")
    last_counter = None
    for i, f in enumerate(fs):
        if crc8_j1850(bytes([0x10, 0x56]) + f[1:]) != f[0]:
            problems.append(f"frame {i}: CRC {f[0]:02x} wrong")
        counter = f[1] & 0x0F
        if last_counter is not None and counter != (last_counter + 1) % 15 and counter != (last_counter + 1) % 16:
            problems.append(f"frame {i}: counter {counter} after {last_counter}")
        last_counter = counter
        override = f[2] | f[3] << 8
        if override != 0:
            problems.append(f"frame {i}: override {override} while nothing is known safe")
    if fs:
        if fs[-1][6] != 6:
            problems.append(f"last frame reason {fs[-1][6]}, expected 6 (Shutdown)")
        if any(f[6] == 6 for f in fs[:-1]):
            problems.append("reason Shutdown before the end")
    if proc.returncode != 0:
        problems.append(f"exit status {proc.returncode}")
    if "event=stop" not in out or "event=start" not in out:
        problems.append("log lacks event=start / event=stop")
    if "state=protective_stop" not in out:
        problems.append("no status line with state=protective_stop")
    # The cycle log: one JSON object per cycle, each in protective stop without a distance.
    lines = open(jsonl).read().splitlines()
    if len(lines) < 50:
        problems.append(f"cycles.jsonl has {len(lines)} lines")
    for i, line in enumerate(lines):
        try:
            c = json.loads(line)
        except ValueError as e:
            problems.append(f"cycles.jsonl line {i + 1}: {e}")
            break
        if c["cycle"] != i + 1 or c["state"] != "protective_stop" or c["distance_m"] is not None \
                or c["speed_limit"] != 0 or "startup" not in c["faults"] or len(c["cameras"]) != 2:
            problems.append(f"cycles.jsonl line {i + 1}: unexpected {line[:200]}")
            break
    if problems:
        print("\n".join(problems[:20]))
        print(out[-2000:])
        return 1
    print(f"ok: {len(fs)} SpeedLimit frames, all override 0 with valid CRC and counter; "
          f"last reason Shutdown; exit 0; {len(lines)} cycle records")
    return 0


if __name__ == "__main__":
    sys.exit(main())
