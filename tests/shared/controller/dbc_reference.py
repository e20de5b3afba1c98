#!/usr/bin/env python3
"""Independent reader of shared/controller/vigil.dbc (no cantools in Debian 12: this parses the
BO_/SG_/BA_/VAL_ lines itself, a weaker oracle than a third-party DBC library) and of the E2E
protection as CONTROLLER_LINK.md states it (its own bitwise CRC-8/SAE-J1850).

usage: dbc_reference.py DBC FRAMES
FRAMES holds lines written by oracle_dbc.cpp:
  MSG <name> <can_id hex> <data code> <cycle ms> <sender>
  FRAME <name> <can_id hex> <16 hex digits> <link id> <signal>=<value> ...
Each MSG line must match the DBC; each FRAME is decoded with the DBC's signal definitions and
its E2E CRC recomputed; values must match (numbers within half a resolution step; names by the
VAL_ table). Exit 0 when all match, 1 otherwise (mismatches printed).
"""
import re
import sys

SG_RE = re.compile(
    r'^\s*SG_\s+(\w+)\s*:\s*(\d+)\|(\d+)@([01])([+-])\s*\(([^,]+),([^)]+)\)\s*'
    r'\[([^|]+)\|([^\]]+)\]\s*"([^"]*)"\s*(.*)$')
BO_RE = re.compile(r'^BO_\s+(\d+)\s+(\w+)\s*:\s*(\d+)\s+(\w+)')
BA_MSG_RE = re.compile(r'^BA_\s+"(\w+)"\s+BO_\s+(\d+)\s+(-?\d+)\s*;')
BA_DEF_DEF_RE = re.compile(r'^BA_DEF_DEF_\s+"(\w+)"\s+"?([^";]*)"?\s*;')
VAL_RE = re.compile(r'^VAL_\s+(\d+)\s+(\w+)\s+(.*);')


def parse_dbc(path):
    msgs, attrs, defaults, vals = {}, {}, {}, {}
    current = None
    with open(path, encoding='ascii') as f:
        for line in f:
            m = BO_RE.match(line)
            if m:
                current = {'id': int(m.group(1)), 'name': m.group(2), 'dlc': int(m.group(3)),
                           'sender': m.group(4), 'signals': {}}
                msgs[current['id']] = current
                continue
            m = SG_RE.match(line)
            if m and current is not None:
                current['signals'][m.group(1)] = {
                    'start': int(m.group(2)), 'length': int(m.group(3)),
                    'intel': m.group(4) == '1', 'signed': m.group(5) == '-',
                    'factor': float(m.group(6)), 'offset': float(m.group(7)),
                    'min': float(m.group(8)), 'max': float(m.group(9)), 'unit': m.group(10)}
                continue
            if not line.strip():
                current = None
            m = BA_MSG_RE.match(line)
            if m:
                attrs[(m.group(1), int(m.group(2)))] = int(m.group(3))
                continue
            m = BA_DEF_DEF_RE.match(line)
            if m:
                defaults[m.group(1)] = m.group(2)
                continue
            m = VAL_RE.match(line)
            if m:
                pairs = re.findall(r'(-?\d+)\s+"([^"]*)"', m.group(3))
                vals[(int(m.group(1)), m.group(2))] = {int(k): v for k, v in pairs}
    return msgs, attrs, defaults, vals


def crc8_sae_j1850(data):
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def raw_signal(data, sig):
    assert sig['intel'], 'only Intel (little-endian) signals are used'
    value = int.from_bytes(bytes(data), 'little')
    raw = (value >> sig['start']) & ((1 << sig['length']) - 1)
    if sig['signed'] and raw & (1 << (sig['length'] - 1)):
        raw -= 1 << sig['length']
    return raw


def main():
    if crc8_sae_j1850(b'123456789') != 0x4B:
        print('crc8 check value wrong')
        return 1
    msgs, attrs, defaults, vals = parse_dbc(sys.argv[1])
    by_name = {m['name']: m for m in msgs.values()}
    errors, frames = [], 0
    with open(sys.argv[2], encoding='ascii') as f:
        lines = [line.split() for line in f if line.strip()]
    for words in lines:
        if words[0] == 'MSG':
            name, can_id, code, cycle, sender = words[1], int(words[2], 16), int(words[3]), \
                int(words[4]), words[5]
            m = by_name.get(name)
            if m is None:
                errors.append(f'{name}: not in the DBC')
                continue
            got = (m['id'], attrs.get(('VigilE2EDataId', m['id'])),
                   attrs.get(('GenMsgCycleTime', m['id']), 0), m['sender'], m['dlc'])
            if got != (can_id, code, cycle, sender, 8):
                errors.append(f'{name}: DBC has {got}, code has {(can_id, code, cycle, sender, 8)}')
        elif words[0] == 'FRAME':
            frames += 1
            name, can_id, data, link = words[1], int(words[2], 16), bytes.fromhex(words[3]), \
                int(words[4])
            m = msgs.get(can_id)
            if m is None or m['name'] != name:
                errors.append(f'{name}: id {can_id:#x} is {m and m["name"]} in the DBC')
                continue
            data_id = link * 256 + attrs[('VigilE2EDataId', can_id)]
            want_crc = crc8_sae_j1850(bytes([data_id & 0xFF, data_id >> 8]) + data[1:])
            sigs = m['signals']
            if raw_signal(data, sigs[name + '_CRC']) != want_crc:
                errors.append(f'{name} {data.hex()}: CRC {data[0]:#04x}, expected {want_crc:#04x}')
            for kv in words[5:]:
                key, want = kv.split('=')
                sig = sigs.get(key)
                if sig is None:
                    errors.append(f'{name}: no signal {key} in the DBC')
                    continue
                raw = raw_signal(data, sig)
                table = vals.get((can_id, key))
                if table is not None and not re.match(r'^-?[\d.]+$', want):
                    got = table.get(raw, f'<raw {raw}>')
                    if got != want:
                        errors.append(f'{name}.{key}: {got}, expected {want}')
                    continue
                phys = raw * sig['factor'] + sig['offset']
                if abs(phys - float(want)) > sig['factor'] / 2 + 1e-9:
                    errors.append(f'{name}.{key}: {phys}, expected {want}')
                elif not sig['min'] - 1e-9 <= phys <= sig['max'] + 1e-9:
                    errors.append(f'{name}.{key}: {phys} outside [{sig["min"]}, {sig["max"]}]')
        else:
            errors.append(f'bad line: {" ".join(words)}')
    for e in errors:
        print(e)
    print(f'dbc_reference: {len(msgs)} messages in the DBC, {frames} frames checked, '
          f'{len(errors)} mismatches')
    return 1 if errors or frames == 0 else 0


if __name__ == '__main__':
    sys.exit(main())
