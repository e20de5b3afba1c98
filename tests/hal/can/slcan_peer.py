#!/usr/bin/env python3
"""The robot controller's end of the link, written from shared/controller/CONTROLLER_LINK.md
alone, on python-can (Debian python3-can, interface 'slcan'): an independent implementation of
the frames, the E2E protection (data id, alive counter, CRC-8/SAE-J1850) and SLCAN.

usage:
  slcan_peer.py peer TTY SAMPLES LIMITS
      sends SAMPLES joint-state samples (JointStateA + B, joint j of sample k = 0.01 k + 0.1 j
      rad) every 10 ms, and checks the first LIMITS SpeedLimit frames it receives: CRC with data
      id 0x5610, counters consecutive, override raw value = 100 * (index mod 101), reason 0,
      reserved bits 0. Exit 0 when all is well, 1 with a message otherwise; gives up after 20 s.
  slcan_peer.py candump FILE
      reads a candump -l log with python-can's CanutilsLogReader and prints
      "frames=N 0x100=N 0x180=N 0x181=N".
"""
import struct
import sys
import time

import can

LINK_ID = 0x56


def crc8(data):
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def protect(code, counter, payload6):
    data_id = LINK_ID * 256 + code
    body = bytes([counter & 0x0F]) + payload6
    return bytes([crc8(bytes([data_id & 0xFF, data_id >> 8]) + body)]) + body


def fail(msg):
    print('slcan_peer: FAIL: ' + msg)
    sys.exit(1)


def peer(tty, samples, limits):
    bus = can.Bus(interface='slcan', channel=tty, bitrate=500000, sleep_after_open=0)
    deadline = time.time() + 20
    sent, got, last_counter = 0, 0, None
    next_send = time.time()
    try:
        while (sent < samples or got < limits) and time.time() < deadline:
            if sent < samples and time.time() >= next_send:
                q = [0.01 * sent + 0.1 * j for j in range(6)]
                raw = [round(x / 0.0002) for x in q]
                a = protect(0x20, sent % 16, struct.pack('<hhh', *raw[0:3]))
                b = protect(0x21, sent % 16, struct.pack('<hhh', *raw[3:6]))
                bus.send(can.Message(arbitration_id=0x180, data=a, is_extended_id=False))
                bus.send(can.Message(arbitration_id=0x181, data=b, is_extended_id=False))
                sent += 1
                next_send += 0.01
            msg = bus.recv(timeout=0.002)
            if msg is None or got >= limits:
                continue
            if msg.arbitration_id != 0x100 or msg.is_extended_id or msg.dlc != 8:
                fail(f'unexpected frame {msg}')
            d = bytes(msg.data)
            want = crc8(bytes([0x10, LINK_ID]) + d[1:])
            if d[0] != want:
                fail(f'SpeedLimit {d.hex()}: CRC {d[0]:#04x}, expected {want:#04x}')
            counter = d[1] & 0x0F
            if last_counter is not None and counter != (last_counter + 1) % 16:
                fail(f'SpeedLimit counter {counter} after {last_counter}')
            last_counter = counter
            override, speed, reason, reserved = struct.unpack('<HHBB', d[2:8])
            if override != 100 * (got % 101) or reason != 0 or reserved != 0 or d[1] & 0xF0:
                fail(f'SpeedLimit #{got} {d.hex()}: override raw {override}, reason {reason}')
            got += 1
    finally:
        bus.shutdown()
    if sent < samples or got < limits:
        fail(f'timed out: sent {sent}/{samples} samples, got {got}/{limits} speed limits')
    print(f'slcan_peer: sent {sent} joint samples, checked {got} speed limits: ok')


def candump(path):
    counts = {}
    n = 0
    for msg in can.CanutilsLogReader(path):
        n += 1
        counts[msg.arbitration_id] = counts.get(msg.arbitration_id, 0) + 1
    print(f'frames={n} 0x100={counts.get(0x100, 0)} 0x180={counts.get(0x180, 0)} '
          f'0x181={counts.get(0x181, 0)}')


if __name__ == '__main__':
    if sys.argv[1] == 'peer':
        peer(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
    else:
        candump(sys.argv[2])
