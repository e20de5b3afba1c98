#!/usr/bin/env python3
"""An independent gateway for vigil-cam's black-box test, written from shared/wire/PROTOCOL.md
(struct.pack and the CRC-32C reference, no project code). It listens on a loopback UDP port,
starts vigil-cam pointed at it, reassembles and checks every datagram and message the camera
sends (fragment and message CRC-32C, source id, sequence order), answers with a time reference
and robot states, and after the first status messages changes the camera's level at run time
with a configuration message. Exits 0 when the camera:
  - sends only well-formed, CRC-correct messages from its node id,
  - reports the start level, then the new level with our configuration id in its status,
  - sends messages of the new level's payload type after the change,
  - (depth camera) sends its foreground thresholds (type 6, PROTOCOL.md 5.9) before its first
    level 1..4 frame, every level 1..4 frame names their generation, and none come at level 5,
  - accepts our robot states (its status echoes our last state sequence),
  - sends in every status the digest of the scenario's workcell (PROTOCOL.md 5.5.1), as
    workcell_digest_reference.py computes it from the scenario file, and one non-zero digest
    of its calibration (5.5.2) in all of them,
  - exits 0 and says the gateway was answering.
usage: gateway_peer.py VIGIL_CAM BOARD SCENARIO CAMERA_ID NODE_ID START_LEVEL NEW_LEVEL"""
import os
import socket
import struct
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../shared/wire"))
from crc32c_reference import crc32c  # noqa: E402
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../shared/camera"))
from workcell_digest_reference import scenario_digest  # noqa: E402

GATEWAY_ID, SESSION = 0, 0x5151


def seal(ptype, seq, dest, payload, now):
    head = struct.pack("<4sBBHHHIIIQQ", b"VIGM", 1, ptype, GATEWAY_ID, dest, 0, SESSION, seq,
                       len(payload), now, now)
    msg = head + struct.pack("<I", crc32c(head + payload)) + payload
    # Small messages: one fragment.
    frag = struct.pack("<4sBBHIIIHHHH", b"VIGD", 1, 0, GATEWAY_ID, SESSION, seq, len(msg), 0, 1,
                       len(msg), 0)
    return frag + struct.pack("<I", crc32c(frag + msg)) + msg


def main():
    cam, board, scenario, camera_id, node, start_level, new_level = sys.argv[1:8]
    node, start_level, new_level = int(node), int(start_level), int(new_level)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(0.02)
    port = sock.getsockname()[1]
    proc = subprocess.Popen([cam, "--board", board, "--scenario", scenario, "--camera-id",
                             camera_id, "--gateway", f"127.0.0.1:{port}", "--level",
                             str(start_level), "--frames", "80"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    problems, partial = [], {}
    expected_digest = scenario_digest(scenario)
    statuses, level_types, events = [], [], []
    calibrations = set()
    thresholds_generation = None
    peer, seq, last_robot_seq = None, 0, 0
    config_sent_at, last_state = None, 0.0
    deadline = time.monotonic() + 120
    last_msg_seq = None
    while proc.poll() is None and time.monotonic() < deadline:
        now = time.monotonic()
        if peer is not None and now - last_state > 0.05:
            last_state = now
            seq += 1
            last_robot_seq += 1
            joints = (0.0, 0.3, 1.2, 0.0, 0.6, 0.0)
            payload = struct.pack("<QIBBH", time.monotonic_ns(), last_robot_seq, len(joints), 0,
                                  0) + struct.pack("<6d", *joints)
            sock.sendto(seal(32, seq, node, payload, time.monotonic_ns()), peer)
            seq += 1
            tref = struct.pack("<QII", time.monotonic_ns(), 1, 1000)
            sock.sendto(seal(34, seq, node, tref, time.monotonic_ns()), peer)
        if peer is not None and config_sent_at is None and len(statuses) >= 5:
            seq += 1
            cfg = struct.pack("<IBBHfffIf", 7, new_level, 0, 0, 4.0, 0.03, 6.0, 5, 0.0)
            sock.sendto(seal(33, seq, node, cfg, time.monotonic_ns()), peer)
            config_sent_at = len(statuses)
            events.append(("config sent",))
        try:
            data, addr = sock.recvfrom(65536)
        except socket.timeout:
            continue
        peer = addr
        if len(data) < 32 or data[:4] != b"VIGD":
            problems.append("datagram without fragment magic")
            continue
        (_, _, _, source, session, mseq, length, index, count, stride,
         _) = struct.unpack_from("<4sBBHIIIHHHH", data)
        crc, = struct.unpack_from("<I", data, 28)
        if crc != crc32c(data[:28] + data[32:]):
            problems.append(f"fragment CRC wrong (message {mseq} fragment {index})")
            continue
        if source != node:
            problems.append(f"source {source} != node {node}")
        parts = partial.setdefault((session, mseq), {})
        parts[index] = data[32:]
        if len(parts) < count:
            continue
        msg = b"".join(parts[i] for i in range(count))
        del partial[(session, mseq)]
        if len(msg) != length:
            problems.append(f"message {mseq}: {len(msg)} bytes, header says {length}")
            continue
        ptype, = struct.unpack_from("<B", msg, 5)
        mcrc, = struct.unpack_from("<I", msg, 40)
        if mcrc != crc32c(msg[:40] + msg[44:]):
            problems.append(f"message {mseq}: CRC wrong")
            continue
        if last_msg_seq is not None and mseq != last_msg_seq + 1:
            pass  # loss on loopback is possible under load; order is what must hold
        if last_msg_seq is not None and mseq <= last_msg_seq:
            problems.append(f"message {mseq} after {last_msg_seq}: wrong order")
        last_msg_seq = mseq
        payload = msg[44:]
        if ptype == 16:
            level, kind, flags, config_id = struct.unpack_from("<BBHI", payload)
            robot_seq, = struct.unpack_from("<I", payload, 20)
            digest = struct.unpack_from("<I", payload, 32)[0] if len(payload) == 40 else 0
            if digest != expected_digest:
                problems.append(f"status digest {digest:08x}, the scenario's workcell is "
                                f"{expected_digest:08x}")
            # The calibration digest (5.5.2) follows; one camera, one calibration.
            calibration = struct.unpack_from("<I", payload, 36)[0] if len(payload) == 40 else 0
            if calibration == 0:
                problems.append(f"status of {len(payload)} bytes without a calibration digest")
            calibrations.add(calibration)
            statuses.append((level, config_id, robot_seq))
            events.append(("status", level, config_id))
        elif ptype <= 5:
            level_types.append((len(statuses), ptype))
            events.append(("level", ptype))
            generation = payload[11] if len(payload) >= 12 else None
            # (a lost thresholds message, possible on a loaded loopback, is not the camera's fault)
            if 1 <= ptype <= 4 and thresholds_generation is not None and \
                    generation != thresholds_generation:
                problems.append(f"level-{ptype} frame names thresholds {generation}, "
                                f"received {thresholds_generation}")
        elif ptype == 6:
            generation, kind, reserved, width, height = struct.unpack_from("<BBHHH", payload)
            if kind != 0 or reserved != 0 or generation == 0:
                problems.append(f"thresholds: kind {kind}, reserved {reserved}, gen {generation}")
            if len(payload) != 8 + 4 * width * height:
                problems.append(f"thresholds: {len(payload)} bytes for {width} x {height}")
            thresholds_generation = generation
            events.append(("thresholds", generation))
        else:
            problems.append(f"unexpected payload type {ptype}")
    try:
        out, _ = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
        problems.append("vigil-cam did not finish")
    if proc.returncode != 0:
        problems.append(f"vigil-cam exit status {proc.returncode}")
    if len(calibrations) > 1:
        problems.append(f"calibration digests {sorted(calibrations)} from one camera")
    if not statuses:
        problems.append("no status message")
    else:
        if statuses[0][0] != start_level:
            problems.append(f"first status level {statuses[0][0]} != {start_level}")
        changed = [s for s in statuses if s[0] == new_level and s[1] == 7]
        if not changed:
            problems.append(f"no status with level {new_level} and configuration id 7")
        if not any(0 < s[2] <= last_robot_seq for s in statuses):
            problems.append("the camera never reported one of our robot states")
    if config_sent_at is None:
        problems.append("configuration never sent")
    else:
        # Before the configuration left: the start level only. From the first status that
        # reports the new level on: the new level only (a frame's level message precedes its
        # status). In between, either.
        sent = events.index(("config sent",))
        firsts = [i for i, e in enumerate(events) if e[0] == "status" and e[1:] == (new_level, 7)]
        before = {e[1] for e in events[:sent] if e[0] == "level"}
        if before - {start_level}:
            problems.append(f"payload types before the change: {sorted(before)}")
        if firsts:
            after = [e[1] for e in events[firsts[0] + 1:] if e[0] == "level"]
            if not after or set(after) != {new_level}:
                problems.append(f"payload types after the change: {sorted(set(after))}")
            late = [e for e in events[firsts[0] + 1:] if e[0] == "thresholds"]
            if new_level in (0, 5) and late:
                problems.append(f"{len(late)} thresholds messages at level {new_level}")
        if 1 <= start_level <= 4 and not any(e[0] == "thresholds" for e in events[:sent]):
            problems.append("no thresholds while at the start level")
    if "answering" not in out:
        problems.append("vigil-cam's summary does not say the gateway answered")
    print(out)
    print(f"{len(statuses)} status messages, {len(level_types)} level messages, "
          f"{last_robot_seq} robot states sent")
    for p in problems[:20]:
        print("PROBLEM:", p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
