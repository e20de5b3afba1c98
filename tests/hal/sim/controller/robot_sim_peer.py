#!/usr/bin/env python3
"""Black-box test of vigil-robot-sim over a pty (SLCAN) or a socketpair (struct can_frame, the
SocketCAN frame path: --can-fd), playing the gateway with an implementation of
its own, written from shared/controller/CONTROLLER_LINK.md: SLCAN text, the E2E protection
(data id, alive counter, CRC-8/SAE-J1850) and the frame layouts. The expected joint speed comes
from the scenario file's trajectory (the ground truth), read with PyYAML.

It runs in lockstep with the simulator: one SpeedLimit is answered to each JointStateB (one per
simulator cycle), so counts are in simulator cycles, not wall-clock time. Phases:
  1. valid limits, override 1.0: the controller runs; joint 1 moves at the trajectory's speed
  2. override 0.5: joint 1 moves at half that speed
  3. no limits: protective stop, reason LimitTimeout, within 3-4 cycles of the last limit (one
     more cycle tolerated for a limit that reached the simulator late: the machine is shared)
  4. valid limits again: running again
  5. corrupted limits (bad CRC): protective stop, reason LimitInvalid, likewise, and
     the status frame's LimitFaults counts them
  6. SIGTERM: exit 0; the log has one line per state change
Every frame from the simulator must pass our E2E checks. Bounded: gives up after 60 s.
"""
import argparse
import os
import pty
import select
import socket
import signal
import struct
import subprocess
import sys
import time
import tty

import yaml

LINK_ID = 0x56
CYCLE_MS = 20
CODES = {0x100: 0x10, 0x180: 0x20, 0x181: 0x21, 0x190: 0x30, 0x1A0: 0x31, 0x701: 0x40}
MODES = {0: 'Init', 1: 'Running', 2: 'ProtectiveStop', 3: 'Fault'}
REASONS = {0: 'None', 1: 'LimitTimeout', 2: 'LimitInvalid', 3: 'LimitZero', 4: 'Internal',
           5: 'NoLimitYet'}


def crc8(data):
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def e2e_crc(can_id, data):
    data_id = LINK_ID * 256 + CODES[can_id]
    return crc8(bytes([data_id & 0xFF, data_id >> 8]) + bytes(data[1:]))


class Failure(Exception):
    pass


class SlcanLine:
    """SLCAN text over the pty master."""

    def __init__(self, fd):
        self.fd = fd
        self.buf = b''

    def write(self, can_id, data):
        os.write(self.fd, f't{can_id:03X}{len(data)}{data.hex().upper()}\r'.encode())

    def read(self):
        """Frames (id, dlc, data) from what is waiting (after at most 0.5 s)."""
        r, _, _ = select.select([self.fd], [], [], 0.5)
        if r:
            try:
                self.buf += os.read(self.fd, 4096)
            except OSError as e:
                raise Failure(f'pty read failed: {e}')
        frames = []
        while b'\r' in self.buf:
            line, self.buf = self.buf.split(b'\r', 1)
            line = line.decode()
            if not line.startswith('t'):
                continue  # the simulator's C/S6/O set-up commands
            dlc = int(line[4])
            frames.append((int(line[1:4], 16), dlc, bytes.fromhex(line[5:5 + 2 * dlc])))
        return frames


class CanFrameSocket:
    """struct can_frame (linux/can.h: u32 can_id, u8 len, 3 pad bytes, u8 data[8]) over a
    SOCK_SEQPACKET socket."""

    def __init__(self, sock):
        self.sock = sock

    def write(self, can_id, data):
        self.sock.send(struct.pack('<IB3x8s', can_id, len(data), data))

    def read(self):
        frames = []
        r, _, _ = select.select([self.sock], [], [], 0.5)
        while r:
            raw = self.sock.recv(64)
            if len(raw) != 16:
                raise Failure(f'{len(raw)}-byte message, not a struct can_frame')
            can_id, dlc, data = struct.unpack('<IB3x8s', raw)
            frames.append((can_id, dlc, data[:dlc]))
            r, _, _ = select.select([self.sock], [], [], 0)
        return frames


class Gateway:
    def __init__(self, line):
        self.line = line
        self.pending = []
        self.counter = 0
        self.last_counter = {}
        self.status = None
        self.frames = 0

    def send_limit(self, override, corrupt=False):
        body = bytes([self.counter & 0x0F]) + struct.pack('<HHBB', round(override * 10000), 1000,
                                                          0, 0)
        crc = e2e_crc(0x100, b'\0' + body)
        if corrupt:
            crc ^= 0x5A
        self.counter = (self.counter + 1) % 16
        self.line.write(0x100, bytes([crc]) + body)

    def next_cycle(self, deadline):
        """Reads until a JointStateB; returns (joint positions of A, statuses seen)."""
        statuses, joints_a = [], None
        while time.time() < deadline:
            while self.pending:
                can_id, data = self.check(*self.pending.pop(0))
                if can_id == 0x180:
                    joints_a = [x * 0.0002 for x in struct.unpack('<hhh', data[2:8])]
                elif can_id == 0x190:
                    st = {'mode': MODES[data[2]], 'reason': REASONS[data[3]],
                          'watchdog': data[4], 'faults': data[5],
                          'override': struct.unpack('<H', data[6:8])[0] / 10000}
                    statuses.append(st)
                    self.status = st
                elif can_id == 0x181:
                    return joints_a, statuses
            self.pending += self.line.read()
        raise Failure('timed out waiting for the simulator')

    def check(self, can_id, dlc, data):
        if dlc != 8 or can_id not in CODES:
            raise Failure(f'unexpected frame {can_id:#x} {data.hex()}')
        if data[0] != e2e_crc(can_id, data):
            raise Failure(f'frame {can_id:#x} {data.hex()}: CRC {data[0]:#04x}, expected '
                          f'{e2e_crc(can_id, data):#04x}')
        counter = data[1] & 0x0F
        last = self.last_counter.get(can_id)
        if last is not None and counter != (last + 1) % 16:
            raise Failure(f'frame {can_id:#x}: counter {counter} after {last}')
        self.last_counter[can_id] = counter
        self.frames += 1
        return can_id, data


def trajectory_speed(scenario):
    with open(scenario, encoding='utf-8') as f:
        wp = yaml.safe_load(f)['robot']['trajectory']
    return (wp[1]['q'][0] - wp[0]['q'][0]) / (wp[1]['t'] - wp[0]['t']), wp[1]['t']


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--sim', required=True)
    ap.add_argument('--scenario', required=True)
    ap.add_argument('--transport', choices=['slcan', 'socketpair'], default='slcan')
    ap.add_argument('--candump', help='also have the simulator log to this file, and read it '
                    'back with python-can (Debian python3-can)')
    args = ap.parse_args()
    speed, segment_end = trajectory_speed(args.scenario)  # joint 1, first segment (rad/s)

    closers = []
    if args.transport == 'slcan':
        master, slave = pty.openpty()
        tty.setraw(slave)
        closers += [lambda: os.close(master), lambda: os.close(slave)]
        link_args, pass_fds, line = ['--slcan', os.ttyname(slave)], (), SlcanLine(master)
    else:
        ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        closers += [ours.close]
        link_args, pass_fds = ['--can-fd', str(theirs.fileno())], (theirs.fileno(),)
        line = CanFrameSocket(ours)
    if args.candump:
        link_args += ['--candump', args.candump]
    sim = subprocess.Popen([args.sim, '--scenario', args.scenario, '--cycle-ms', str(CYCLE_MS),
                            '--log-every', '0.5'] + link_args, pass_fds=pass_fds,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if args.transport != 'slcan':
        theirs.close()
    gw = Gateway(line)
    deadline = time.time() + 60
    dt = CYCLE_MS / 1000
    try:
        def phase(cycles, override=None, corrupt=False, until=None):
            """Runs cycles; returns (joint-1 positions, cycles until `until`(status) held)."""
            q1 = []
            for n in range(1, cycles + 1):
                joints, statuses = gw.next_cycle(deadline)
                if joints is not None:
                    q1.append(joints[0])
                if until and any(until(s) for s in statuses):
                    # A step sends JointStateA/B, then the status: statuses read before the n-th
                    # JointStateB came from the step before it.
                    return q1, n - 1
                if override is not None:
                    gw.send_limit(override, corrupt)
            return q1, None

        def mean_step(q):
            return (q[-1] - q[0]) / (len(q) - 1)

        # 1. Full speed (start-up: 5 valid cycles, then a ramp of 0.5 s = 25 cycles).
        q1, _ = phase(100, 1.0)
        if gw.status is None or gw.status['mode'] != 'Running':
            raise Failure(f'not running after 100 cycles of valid limits: {gw.status}')
        full = mean_step(q1[-50:])
        want = speed * dt
        if abs(full - want) > 0.1 * abs(want):
            raise Failure(f'full speed: joint 1 moves {full:.5f} rad/cycle, trajectory says '
                          f'{want:.5f}')
        # 2. Half speed.
        q1, _ = phase(75, 0.5)
        half = mean_step(q1[-50:])
        if abs(half / full - 0.5) > 0.05:
            raise Failure(f'override 0.5: joint 1 moves {half:.5f} rad/cycle vs {full:.5f} at 1.0')
        if abs(gw.status['override'] - 0.5) > 1e-3:
            raise Failure(f'status reports override {gw.status["override"]}')
        # 3. Missing limits.
        _, n_missing = phase(50, None, until=lambda s: s['mode'] == 'ProtectiveStop')
        if n_missing is None or not 3 <= n_missing <= 5 or gw.status['reason'] != 'LimitTimeout':
            raise Failure(f'missing limits: stop after {n_missing} cycles, status {gw.status}')
        # 4. Resume.
        _, n_resume = phase(50, 1.0, until=lambda s: s['mode'] == 'Running')
        if n_resume is None or n_resume > 10:
            raise Failure(f'no resumption after valid limits ({n_resume} cycles)')
        phase(10, 1.0)
        # 5. Corrupted limits.
        _, n_corrupt = phase(50, 1.0, corrupt=True,
                             until=lambda s: s['mode'] == 'ProtectiveStop')
        if n_corrupt is None or not 3 <= n_corrupt <= 5 or gw.status['reason'] != 'LimitInvalid':
            raise Failure(f'corrupted limits: stop after {n_corrupt} cycles, status {gw.status}')
        if gw.status['faults'] < n_corrupt - 2:
            raise Failure(f'status counts {gw.status["faults"]} faults, {n_corrupt} sent')
        # 6. Clean shutdown.
        sim.send_signal(signal.SIGTERM)
        out, _ = sim.communicate(timeout=10)
        if sim.returncode != 0:
            raise Failure(f'exit {sim.returncode} after SIGTERM')
        for want_line in ('state mode=running reason=none',
                          'state mode=protective_stop reason=limit_timeout',
                          'state mode=protective_stop reason=limit_invalid', 'limits accepted='):
            if want_line not in out:
                raise Failure(f'log lacks "{want_line}":\n{out}')
        logged = ''
        if args.candump:
            import can  # python-can's own candump reader: an independent parser of the log
            msgs = list(can.CanutilsLogReader(args.candump))
            if len(msgs) < gw.frames:
                raise Failure(f'candump log has {len(msgs)} frames, {gw.frames} were received')
            if not any(m.arbitration_id == 0x100 for m in msgs):
                raise Failure('candump log lacks the received SpeedLimit frames')
            logged = f'; candump log read back: {len(msgs)} frames'
        print(f'robot_sim_peer: ok ({args.transport}): joint 1 {full / dt:.3f} rad/s at 1.0 (trajectory {speed:.3f}), '
              f'{half / dt:.3f} at 0.5; stop after {n_missing} cycles without limits, '
              f'{n_corrupt} with corrupted ones; resumed after {n_resume}; '
              f'{gw.frames} frames checked{logged}')
        return 0
    except Failure as e:
        print(f'robot_sim_peer: FAIL: {e}')
        return 1
    finally:
        if sim.poll() is None:
            sim.kill()
            out, _ = sim.communicate()
            print('--- simulator output ---\n' + (out or ''))
        for close in closers:
            close()


if __name__ == '__main__':
    sys.exit(main())
