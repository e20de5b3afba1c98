"""Compares a digest computed by an independent implementation with the example value that
shared/wire/PROTOCOL.md states after `phrase` (e.g. "example's digest is")."""
import re


def check(computed, protocol_path, phrase):
    with open(protocol_path, encoding="utf-8") as f:
        text = f.read()
    words = r"\s+".join(re.escape(w) for w in phrase.split())
    m = re.search(words + r"\s+`0x([0-9A-F]{8})`", text)
    if not m:
        print(f"PROTOCOL.md states no value after '{phrase}'")
        return 1
    stated = int(m.group(1), 16)
    print(f"computed 0x{computed:08X}, PROTOCOL.md states 0x{stated:08X}")
    return 0 if computed == stated else 1
