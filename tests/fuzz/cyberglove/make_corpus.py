#!/usr/bin/env python3
"""Writes the seed corpus of fuzz_cyberglove (corpus/*.bin): byte 0 = format selector, byte 1 = piece size,
then device bytes (records of each format, replies, garbage). Run from this folder: python3 make_corpus.py"""
import os, random

rng = random.Random(1)

def rec(n, ticks=None, status=None, err=None, lead=0x53):
    out = bytearray([lead]) + bytes(rng.randint(1, 255) for _ in range(n))
    if ticks is not None:
        b = [(ticks >> (8 * i)) & 0xFF for i in range(4)]
        flags = 0x80
        for i in range(4):
            if b[i] == 0:
                flags |= 1 << i
                b[i] = 0x5A
        out += bytes([flags] + b)
    if status is not None:
        out.append(0x80 | status)
    if err:
        out += b"e" + err.encode()
    return bytes(out + b"\0")

def hires():
    vals = b"".join(rng.randint(1, 4094).to_bytes(2, "big") for _ in range(22))
    return b"12:34:56:07:1S" + vals + b"\r\n\0"

seeds = {
    "plain22": bytes([21, 40]) + b"".join(rec(22) for _ in range(6)),
    "ts_status18": bytes([113, 7]) + b"".join(rec(18, t, 5) for t in (0, 0x100, 0x10000, 0xFFFFFFFF)),
    "errors18": bytes([113, 13]) + rec(18, 77, 1, "s") + rec(18, 78, 0, "g") + rec(18, 79, 1),
    "garbage22": bytes([21, 3]) + b"\x11\x22\x00S\x00G\x7f" + rec(22) + rec(22)[:9] + rec(22),
    "hires": bytes([152, 61]) + b"09:\r\n\0" + hires() + hires()[:30] + hires(),
    "replies": bytes([21, 64]) + b"\xf1?" + b"?G\x03\0?T\x04\x80\x00\x01\0T\0e?\0\x03\0\x12\r\n\0?i\r\nCyberGlove\r\n\0",
}
os.makedirs("corpus", exist_ok=True)
for name, data in seeds.items():
    with open(f"corpus/{name}.bin", "wb") as f:
        f.write(data)
