#!/usr/bin/env python3
"""Writes fuzz_framing's seed corpus: graspd.v1.ClientMessage frames, varint-delimited, wire-encoded by hand.
Each file: control byte (low nibble = number of piece sizes, bit 4 = 64-byte cap), the piece sizes, the stream.
Run from this folder: python3 make_corpus.py"""
import struct


def varint(n):
    out = bytearray()
    while n >= 0x80:
        out.append((n & 0x7F) | 0x80)
        n >>= 7
    out.append(n)
    return bytes(out)


def field(num, wire, payload):
    key = varint((num << 3) | wire)
    if wire == 0:
        return key + varint(payload)
    if wire == 1:
        return key + struct.pack("<d", payload)
    return key + varint(len(payload)) + payload  # wire type 2


def vec3(x, y, z):
    return field(1, 1, x) + field(2, 1, y) + field(3, 1, z)


def frame(body):
    return varint(len(body)) + body


def client(request_id, body_field, body):
    return field(1, 0, request_id) + field(body_field, 2, body)


subscribe = client(1, 10, field(1, 2, bytes([1, 2])) + field(2, 0, 1) + field(3, 0, 64))
authenticate = client(2, 11, field(1, 2, b"s3cret-token"))
get_status = client(3, 12, b"")
set_object = client(4, 13, field(1, 2, b"cup") + field(2, 2, vec3(0.4, 0.0, 0.9)) + field(3, 2, vec3(0.08, 0.08, 0.2)))
load_tree = client(5, 14, field(1, 2, b"/var/lib/graspd/S01.tree"))
session_start = client(6, 15, field(1, 2, b"S01") + field(2, 2, b"cup") + field(3, 2, varint(0) + varint(30) + varint(90)) + field(4, 0, 3))
controls = b"".join(frame(client(7 + i, f, b"")) for i, f in enumerate(range(16, 22)))

seeds = {
    "one_get_status": bytes([0]) + frame(get_status),
    "subscribe_split_1": bytes([1, 0]) + frame(subscribe),
    "session_mixed_pieces": bytes([3, 0, 2, 6]) + frame(authenticate) + frame(session_start) + frame(set_object),
    "all_controls_split_3": bytes([1, 2]) + frame(load_tree) + controls,
    "cut_mid_frame": bytes([2, 4, 1]) + frame(subscribe) + frame(set_object)[:9],
    "oversize_small_cap": bytes([0x11, 7]) + frame(get_status) + frame(set_object),
    "bad_varint": bytes([1, 3]) + frame(get_status) + bytes([0xFF] * 11),
    "not_an_envelope": bytes([0]) + frame(get_status) + frame(bytes([0x0A, 0x05, 0x01])),
}
for name, data in seeds.items():
    with open("corpus/" + name, "wb") as f:
        f.write(data)
