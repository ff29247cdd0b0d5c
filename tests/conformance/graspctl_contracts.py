#!/usr/bin/python3
"""graspctl's public contracts, checked from outside the C++ code (docs/device-cyberglove.md, docs/device-gypsy.md,
docs/tags-and-queries.md, README "graspctl").

The byte streams are made here by encoders written from the docs alone, never by the project's encoders, and the
move-tree answers are checked against a plain reference of the documented rule. A part exits 1 naming each case
that failed.

usage: graspctl_contracts.py GRASPCTL PART     (PART: cyberglove | gypsy | matcher | errors)
"""
import json
import math
import os
import random
import subprocess
import sys
import tempfile

GRASPCTL = None
WORK = None
FAILED = []
PASSED = []


def check(name, ok, detail=""):
    (PASSED if ok else FAILED).append(name)
    print(("pass " if ok else "FAIL ") + name + ("" if ok else ": " + str(detail)))


def run(args, stdin=None):
    proc = subprocess.run([GRASPCTL] + args, input=stdin, capture_output=True, timeout=60)
    return proc.returncode, proc.stdout.decode(), proc.stderr.decode()


def write(name, data):
    path = os.path.join(WORK, name)
    with open(path, "wb" if isinstance(data, bytes) else "w") as f:
        f.write(data)
    return path


def json_lines(text):
    return [json.loads(line) for line in text.splitlines() if line.strip()]


def totals(stderr):
    """The last JSON object on stderr: decode's totals line."""
    for line in reversed(stderr.splitlines()):
        line = line.strip()
        if line.startswith("{"):
            return json.loads(line)
    return {}


# ------------------------------------------------------------------------------------------------ CyberGlove
# Record: lead 'S' (streamed) or 'G' (polled), one byte per sensor (1..255), optional timestamp (flag byte, four
# count bytes least significant first, a count byte that is 0 sent as a placeholder and flagged), optional status
# byte (0x80 | light << 2 | switch << 1 | plugged), optional error pair 'e' code, then NUL.

def glove_timestamp(ticks, placeholder=0x7F, top_bit=True):
    count = list(ticks.to_bytes(4, "little"))
    flags = 0x80 if top_bit else 0x00
    for i, b in enumerate(count):
        if b == 0:
            flags |= 1 << i
            count[i] = placeholder
    return bytes([flags] + count)


def glove_record(raw, lead=b"S", ticks=None, status=None, error=None, placeholder=0x7F, top_bit=True):
    out = bytearray(lead) + bytes(raw)
    if ticks is not None:
        out += glove_timestamp(ticks, placeholder, top_bit)
    if status is not None:
        plugged, switch, light = status
        out.append(0x80 | (light << 2) | (switch << 1) | plugged)
    if error is not None:
        out += b"e" + error.encode()
    out.append(0)
    return bytes(out)


def glove_expect(raw, lead="S", ticks=None, status=None, error=None):
    st = None
    if status is not None:
        st = {"plugged": bool(status[0]), "switch": bool(status[1]), "light": bool(status[2])}
    return {"kind": lead, "raw": list(raw), "ticks": ticks, "status": st, "error": error}


def glove_got(rec):
    st = rec.get("status")
    if st is not None:
        st = {k: bool(st.get(k)) for k in ("plugged", "switch", "light")}
    return {"kind": rec.get("kind"), "raw": rec.get("raw"), "ticks": rec.get("ticks"), "status": st,
            "error": rec.get("error")}


def sensor_bytes(rng, n, with_leads=True):
    values = [rng.randint(1, 255) for _ in range(n)]
    if with_leads and n >= 4:  # sensor bytes that equal a lead byte must not start a record
        values[1], values[n // 2] = 0x53, 0x47
    return values


def glove_decode_case(name, args, data, want, want_discarded=None, want_bad=None):
    path = write(name.replace(" ", "_") + ".bin", data)
    rc, out, err = run(["decode", "--device", "cyberglove"] + args + [path])
    try:
        got = [glove_got(r) for r in json_lines(out)]
    except ValueError as e:
        check(name, False, f"stdout is not JSON lines: {e}")
        return
    ok = rc == 0 and got == want
    detail = f"rc {rc}, {len(got)} records, want {len(want)}; first difference " + next(
        (f"#{i}: got {g} want {w}" for i, (g, w) in enumerate(zip(got, want)) if g != w), "in the count")
    check(name, ok, detail + f"; stderr {err[-200:]!r}")
    t = totals(err)
    if want_discarded is not None:
        check(name + ": discarded bytes counted", t.get("discarded_bytes") == want_discarded, t)
    if want_bad is not None:
        check(name + ": bad records counted", t.get("bad_records") == want_bad, t)
    if want is not None:
        check(name + ": records counted", t.get("records") == len(want), t)


def cyberglove(rng):
    # 22 sensors, no options: 24-byte records, sensor bytes equal to 'S' and 'G' among them.
    data, want = b"", []
    for _ in range(30):
        raw = sensor_bytes(rng, 22)
        data += glove_record(raw)
        want.append(glove_expect(raw))
    glove_decode_case("cyberglove 22 sensors", ["--sensors", "22"], data, want, want_discarded=0, want_bad=0)

    # 18 sensors with timestamp and status; counts with zero bytes (placeholders of any value, with and without
    # the flag byte's top bit), every status combination.
    data, want = b"", []
    tick_values = [0, 1, 0x100, 0x10000, 0x01000000, 0xFFFFFFFF, 0x00FF00FF, 123456789]
    for i in range(24):
        raw = sensor_bytes(rng, 18)
        ticks = tick_values[i % len(tick_values)] if i < len(tick_values) else rng.randint(0, 2**32 - 1)
        status = ((i >> 0) & 1, (i >> 1) & 1, (i >> 2) & 1)
        data += glove_record(raw, ticks=ticks, status=status, placeholder=rng.randint(1, 255), top_bit=i % 2 == 0)
        want.append(glove_expect(raw, ticks=ticks, status=status))
    glove_decode_case("cyberglove 18 sensors + timestamp + status", ["--sensors", "18", "--timestamp", "--status"],
                      data, want, want_discarded=0, want_bad=0)

    # 22 sensors + timestamp: the 29-byte record.
    data, want = b"", []
    for i in range(10):
        raw = sensor_bytes(rng, 22)
        ticks = 1000 + 1152 * i
        data += glove_record(raw, ticks=ticks)
        want.append(glove_expect(raw, ticks=ticks))
    glove_decode_case("cyberglove 22 sensors + timestamp", ["--sensors", "22", "--timestamp"], data, want)

    # Polled records ('G') and a record carrying an error pair before its NUL.
    raw1, raw2, raw3 = sensor_bytes(rng, 22), sensor_bytes(rng, 22), sensor_bytes(rng, 22)
    data = glove_record(raw1, lead=b"G") + glove_record(raw2, error="s") + glove_record(raw3, lead=b"G")
    want = [glove_expect(raw1, lead="G"), glove_expect(raw2, error="es"), glove_expect(raw3, lead="G")]
    glove_decode_case("cyberglove polled records and an error pair", ["--sensors", "22"], data, want)

    # Garbage before, between and after records: every garbage byte counted, every record kept.
    data, want, garbage = b"", [], 0
    for i in range(12):
        junk = bytes(rng.choice([0x11, 0x13, 0x7F, 0xFE, 0x22]) for _ in range(i % 4 + 1))
        data += junk
        garbage += len(junk)
        raw = sensor_bytes(rng, 22, with_leads=False)
        data += glove_record(raw)
        want.append(glove_expect(raw))
    glove_decode_case("cyberglove garbage between records", ["--sensors", "22"], data, want)
    path = write("cyberglove_garbage_totals.bin", data)
    _, _, err = run(["decode", "--device", "cyberglove", "--sensors", "22", path])
    check("cyberglove garbage between records: discarded bytes > 0", totals(err).get("discarded_bytes", 0) > 0,
          totals(err))

    # A record one sensor short, and one with a 0 where a sensor byte belongs: both discarded, the decoder
    # resynchronises on the next record.
    good1, good2, good3 = sensor_bytes(rng, 22), sensor_bytes(rng, 22), sensor_bytes(rng, 22)
    short = glove_record(sensor_bytes(rng, 21, with_leads=False))
    zeroed = bytearray(glove_record(sensor_bytes(rng, 22, with_leads=False)))
    zeroed[9] = 0
    data = glove_record(good1) + short + glove_record(good2) + bytes(zeroed) + glove_record(good3)
    path = write("cyberglove_bad_records.bin", data)
    rc, out, err = run(["decode", "--device", "cyberglove", "--sensors", "22", path])
    got = [glove_got(r) for r in json_lines(out)]
    kept = [r for r in got if r["raw"] in (good1, good2, good3)]
    check("cyberglove malformed records are discarded, the good ones kept",
          rc == 0 and kept == [glove_expect(good1), glove_expect(good2), glove_expect(good3)] and len(got) == 3,
          f"rc {rc}, got {got}")
    t = totals(err)
    check("cyberglove malformed records are counted",
          t.get("bad_records", 0) + t.get("discarded_bytes", 0) > 0 and t.get("records") == 3, t)

    # The same stream as a capture file: the options come from its header, and only device -> host lines count.
    raws = [sensor_bytes(rng, 18) for _ in range(5)]
    lines = ["# graspd-capture 1", "# device: cyberglove", "# serial: 115200 8N1", "# sensors: 18",
             "# timestamp: 1", "# status: 0", "# hires: 0", "# some-future-key: kept and ignored",
             "0.000000 > 03", "0.010000 < 03 00"]
    for i, raw in enumerate(raws):
        rec = glove_record(raw, ticks=500 + i)
        lines.append(f"{0.1 + i * 0.01:.6f} < " + " ".join(f"{b:02x}" for b in rec))
    path = write("cyberglove.cap", "\n".join(lines) + "\n")
    rc, out, err = run(["decode", "--device", "cyberglove", path])
    got = [glove_got(r) for r in json_lines(out)]
    want = [glove_expect(raw, ticks=500 + i) for i, raw in enumerate(raws)]
    check("cyberglove capture file: options from its header", rc == 0 and got == want, f"rc {rc}, got {got}")

    # Standard input.
    raw = sensor_bytes(rng, 22)
    rc, out, _ = run(["decode", "--device", "cyberglove", "--sensors", "22", "-"], stdin=glove_record(raw) * 3)
    check("cyberglove from stdin", rc == 0 and [glove_got(r) for r in json_lines(out)] == [glove_expect(raw)] * 3,
          out)

    # A record split across chunk boundaries of a capture file decodes as one record.
    raw = sensor_bytes(rng, 22)
    rec = glove_record(raw)
    lines = ["# graspd-capture 1", "# device: cyberglove", "# sensors: 22", "# timestamp: 0", "# status: 0",
             "0.000000 < " + " ".join(f"{b:02x}" for b in rec[:7]),
             "0.001000 < " + " ".join(f"{b:02x}" for b in rec[7:])]
    rc, out, _ = run(["decode", "--device", "cyberglove", write("split.cap", "\n".join(lines) + "\n")])
    check("cyberglove record split over two capture lines",
          rc == 0 and [glove_got(r) for r in json_lines(out)] == [glove_expect(raw)], out)


# ------------------------------------------------------------------------------------------------ Gypsy
# Serial frame: "GY", version 1, channel count N (1..48), counter (u16 LE), flags (bit 4: gyro block), N channels
# (u16 LE, 0..4095), optional gyro (3 x i16 LE), CRC-16/CCITT-FALSE over version..end of payload, big-endian.

def ccitt_false(data):
    crc = 0xFFFF
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else crc << 1
            crc &= 0xFFFF
    return crc


def exo_frame(counter, flags, channels, gyro=None, version=1, count=None, corrupt=False):
    if gyro is not None:
        flags |= 0x10
    body = bytes([version, len(channels) if count is None else count]) + counter.to_bytes(2, "little") + bytes([flags])
    body += b"".join(v.to_bytes(2, "little") for v in channels)
    if gyro is not None:
        body += b"".join(v.to_bytes(2, "little", signed=True) for v in gyro)
    crc = ccitt_false(body) ^ (0x0001 if corrupt else 0)
    return b"GY" + body + crc.to_bytes(2, "big")


def exo_expect(counter, flags, channels, gyro=None):
    return {"counter": counter, "flags": flags | (0x10 if gyro is not None else 0), "channels": list(channels),
            "gyro": list(gyro) if gyro is not None else None}


def exo_got(rec):
    return {k: rec.get(k) for k in ("counter", "flags", "channels", "gyro")}


def exo_decode(name, args, data, suffix=".bin"):
    path = write(name.replace(" ", "_") + suffix, data)
    rc, out, err = run(["decode", "--device", "gypsy"] + args + [path])
    return rc, [exo_got(r) for r in json_lines(out)], totals(err)


def gypsy(rng):
    # 7 channels, every foot-contact combination, the counter wrapping (not a gap).
    data, want = b"", []
    for i in range(20):
        counter = (65530 + i) % 65536
        ch = [rng.randint(0, 4095) for _ in range(7)]
        data += exo_frame(counter, i % 16, ch)
        want.append(exo_expect(counter, i % 16, ch))
    rc, got, t = exo_decode("gypsy 7 channels", [], data)
    check("gypsy serial 7 channels, counter wrapping", rc == 0 and got == want, f"rc {rc}, got {got[:2]}")
    check("gypsy serial: a wrapping counter is no gap", t.get("gaps") == 0 and t.get("frames") == 20, t)

    # 18 channels with the gyro block (negative rates included), 48 channels, 1 channel.
    data, want = b"", []
    for i, n in enumerate([18, 18, 48, 1, 18]):
        ch = [rng.randint(0, 4095) for _ in range(n)]
        gyro = [rng.randint(-32768, 32767) for _ in range(3)] if i != 2 else None
        data += exo_frame(100 + i, 0, ch, gyro)
        want.append(exo_expect(100 + i, 0, ch, gyro))
    rc, got, _ = exo_decode("gypsy gyro", [], data)
    check("gypsy serial: gyro block, 1 and 48 channels", rc == 0 and got == want, f"rc {rc}, got {got}")

    # Dropped and counted: a CRC failure, an unknown version, a count of 0 and of 49; the frames around them kept.
    ch = lambda: [rng.randint(0, 4095) for _ in range(7)]
    good = [ch() for _ in range(5)]
    data = (exo_frame(1, 0, good[0]) + exo_frame(2, 0, ch(), corrupt=True) + exo_frame(3, 0, good[1])
            + exo_frame(4, 0, ch(), version=2) + exo_frame(5, 0, good[2]) + exo_frame(6, 0, [], count=0)
            + exo_frame(7, 0, good[3]) + exo_frame(8, 0, [0] * 49) + exo_frame(9, 0, good[4]))
    rc, got, t = exo_decode("gypsy bad frames", [], data)
    want = [exo_expect(c, 0, g) for c, g in zip([1, 3, 5, 7, 9], good)]
    check("gypsy serial: bad frames dropped, good ones kept", rc == 0 and got == want, f"rc {rc}, got {got}")
    check("gypsy serial: bad frames counted", t.get("bad_frames", 0) + t.get("discarded_bytes", 0) > 0
          and t.get("frames") == 5, t)

    # Sync bytes inside a frame (a counter of 0x5947 is "GY" on the wire) and a stray 'G' before a frame: the
    # decoder hunts from the byte after a failed sync.
    c1, c2 = ch(), ch()
    data = b"G" + exo_frame(0x5947, 0, c1) + b"GYG" + exo_frame(0x5948, 0, c2)
    rc, got, _ = exo_decode("gypsy sync inside data", [], data)
    check("gypsy serial: resync on sync bytes in data and stray sync bytes",
          rc == 0 and got == [exo_expect(0x5947, 0, c1), exo_expect(0x5948, 0, c2)], f"rc {rc}, got {got}")

    # A jump in the counter is a gap, counted.
    data = exo_frame(10, 0, ch()) + exo_frame(11, 0, ch()) + exo_frame(15, 0, ch()) + exo_frame(16, 0, ch())
    rc, got, t = exo_decode("gypsy gap", [], data)
    check("gypsy serial: a counter jump is a gap", rc == 0 and len(got) == 4 and t.get("gaps") == 1, t)

    # CAN: a candump log of the frame set (sync at the base id, DLC 3; group k at base + 1 + k, DLC 8).
    def can_frame_set(base, counter, flags, channels):
        lines = [(base, counter.to_bytes(2, "little") + bytes([flags]))]
        for k in range((len(channels) + 3) // 4):
            group = channels[4 * k:4 * k + 4] + [0] * (4 - len(channels[4 * k:4 * k + 4]))
            lines.append((base + 1 + k, b"".join(v.to_bytes(2, "little") for v in group)))
        return lines

    def candump(frames, header):
        t0 = 1700000000.0
        out = list(header)
        for i, (can_id, payload) in enumerate(frames):
            out.append(f"({t0 + i * 0.001:.6f}) can0 {can_id:03X}#{payload.hex().upper()}")
        return "\n".join(out) + "\n"

    frames, want = [], []
    for i in range(8):
        chans = [rng.randint(0, 4095) for _ in range(7)]
        frames += can_frame_set(0x300, 40 + i, i % 16, chans)
        want.append(exo_expect(40 + i, i % 16, chans))
    rc, got, t = exo_decode("gypsy can", ["--can", "--can-channels", "7"], candump(frames, []), ".candump")
    check("gypsy CAN: frame sets reassembled", rc == 0 and got == want, f"rc {rc}, got {got[:2]}, totals {t}")
    rc, got, _ = exo_decode("gypsy can header", ["--can"], candump(frames, ["# channels: 7"]), ".candump")
    check("gypsy CAN: channel count from the log's header", rc == 0 and got == want, f"rc {rc}, got {got[:2]}")

    # Another base id, and a frame set missing a group: that frame dropped, the others kept.
    frames, want = [], []
    for i in range(4):
        chans = [rng.randint(0, 4095) for _ in range(10)]
        fs = can_frame_set(0x120, i, 0, chans)
        if i == 2:
            del fs[2]
        else:
            want.append(exo_expect(i, 0, chans))
        frames += fs
    rc, got, _ = exo_decode("gypsy can base", ["--can", "--can-channels", "10", "--can-base-id", "0x120"],
                            candump(frames, []), ".candump")
    check("gypsy CAN: another base id, an incomplete frame dropped", rc == 0 and got == want, f"rc {rc}, got {got}")


# ------------------------------------------------------------------------------------------------ matcher
# Reference of the documented query rule: unit-scaled 9-D arm feature with per-component weights; C1 = tags within
# tau (else all, fallback); C2 = tags of C1 in the zone's cf band, edges included (else those nearest the band,
# fallback); the answer is the nearest of C2, ties by clip id then frame. Zones from the box grown by the margin.

def unit(v):
    n = math.sqrt(sum(x * x for x in v))
    return [x / n for x in v] if n > 0 else [0.0, 0.0, 0.0]


def arm_distance(a, b, weights):
    total = 0.0
    for w, key in zip(weights, ("velocity", "pole", "forearm")):
        ua, ub = unit(a[key]), unit(b[key])
        total += w * sum((x - y) ** 2 for x, y in zip(ua, ub))
    return math.sqrt(total)


def zone_of(effector, obj, near_scale=1.5):
    margin = obj.get("margin", 0.0)
    half = [(s + 2 * margin) / 2 for s in obj["size"]]
    within = lambda k: all(abs(e - c) <= k * h for e, c, h in zip(effector, obj["center"], half))
    return "inside" if within(1.0) else ("near" if within(near_scale) else "far")


def band_gap(cf, band):
    lo, hi = band
    if cf <= lo:
        return lo - cf
    if cf >= hi:
        return cf - hi
    return 0.0


DEFAULT_BANDS = {"far": (0.5, math.inf), "near": (0.2, 0.5), "inside": (-math.inf, 0.1)}


def reference_answer(tags, query, tau, weights=(1, 1, 1), bands=DEFAULT_BANDS):
    scored = [(arm_distance(query["arm"], t["arm"], weights), t) for t in tags]
    c1 = [s for s in scored if s[0] <= tau]
    fallback = not c1
    if not c1:
        c1 = scored
    zone = zone_of(query["effector"], query["object"])
    c2 = [s for s in c1 if band_gap(s[1]["cf"], bands[zone]) == 0.0]
    if not c2:
        nearest = min(band_gap(s[1]["cf"], bands[zone]) for s in c1)
        c2 = [s for s in c1 if band_gap(s[1]["cf"], bands[zone]) == nearest]
        fallback = True
    best = min(c2, key=lambda s: (s[0], s[1]["clip"], s[1]["frame"]))
    return {"clip": best[1]["clip"], "frame": best[1]["frame"], "distance": best[0], "zone": zone,
            "fallback": fallback}


def random_arm(rng):
    return {k: [rng.gauss(0, 1) for _ in range(3)] for k in ("velocity", "pole", "forearm")}


def make_tags(rng, count):
    tags = []
    for i in range(count):
        tags.append({"clip": f"S{1 + i % 3:02d}-a{(i % 4) * 30:02d}-t{1 + i // 12:02d}", "frame": 10 * (i % 9),
                     "arm": random_arm(rng), "cf": round(rng.random(), 3),
                     "hand": [round(rng.uniform(0, 1.5), 4) for _ in range(22)]})
    # Ties at the same distance: the rule picks the lowest clip id, then the lowest frame, whatever the order of
    # the tag lines. A twin of tag 0 (the same unit feature from vectors scaled by a power of two, so exactly, and the same cf) in a clip with a
    # lower id and a higher frame is listed after it, and two twins of tag 1 differ in frame only.
    scaled = lambda arm, k: {key: [k * x for x in v] for key, v in arm.items()}
    tags.append({"clip": "S00-a00-t01", "frame": 90, "arm": scaled(tags[0]["arm"], 4.0), "cf": tags[0]["cf"],
                 "hand": [0.2] * 22})
    tags.append({"clip": tags[1]["clip"], "frame": tags[1]["frame"] + 200, "arm": scaled(tags[1]["arm"], 0.5),
                 "cf": round(min(1.0, tags[1]["cf"] + 0.001), 3), "hand": [0.3] * 22})
    tags.append({"clip": tags[1]["clip"], "frame": tags[1]["frame"] + 100, "arm": scaled(tags[1]["arm"], 2.0),
                 "cf": round(min(1.0, tags[1]["cf"] + 0.001), 3), "hand": [0.4] * 22})
    return tags


def make_queries(rng, tags, count):
    queries = []
    for i in range(count):
        base = tags[rng.randrange(len(tags))]["arm"] if i % 5 else tags[(i // 5) % 2]["arm"]
        noise = 0.0 if i % 5 == 0 else (0.1, 0.3, 1.0)[i % 3]
        arm = {k: [x + rng.gauss(0, noise) for x in v] for k, v in base.items()}
        center = [rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(0.8, 1.2)]
        size = [rng.uniform(0.03, 0.2) for _ in range(3)]
        obj = {"center": center, "size": size}
        margin = 0.0
        if i % 4 == 1:
            margin = round(rng.uniform(0.0, 0.1), 3)
            obj["margin"] = margin
        # effector at a chosen multiple of the grown half-size, off every boundary
        k = (0.4, 1.25, 2.2, 0.9, 1.45)[i % 5]
        sign = [rng.choice((-1, 1)) for _ in range(3)]
        effector = [c + sg * k * (s + 2 * margin) / 2 * f for c, s, sg, f in
                    zip(center, size, sign, (1.0, rng.uniform(0, 0.95), rng.uniform(0, 0.95)))]
        queries.append({"arm": arm, "effector": effector, "object": obj})
    return queries


def compare_answers(name, tags, queries, got, tau, weights=(1, 1, 1), bands=DEFAULT_BANDS):
    if len(got) != len(queries):
        check(name, False, f"{len(got)} answers for {len(queries)} queries")
        return
    bad = []
    for i, (q, g) in enumerate(zip(queries, got)):
        w = reference_answer(tags, q, tau, weights, bands)
        same = all(g.get(k) == w[k] for k in ("clip", "frame", "zone", "fallback"))
        if not same or abs(float(g.get("distance", -1)) - w["distance"]) > 1e-6:
            bad.append(f"query {i}: got {g}, want {w}")
    check(name, not bad, "; ".join(bad[:3]) + (f" (+{len(bad) - 3} more)" if len(bad) > 3 else ""))


def build_tree(name, tags, extra=()):
    tags_path = write(name + "_tags.jsonl", "".join(json.dumps(t) + "\n" for t in tags))
    tree_path = os.path.join(WORK, name + ".tree")
    rc, _, err = run(["tree", "build", "--tags", tags_path, "-o", tree_path] + list(extra))
    check(f"{name}: tree build", rc == 0, err[-300:])
    return tree_path


def answers(tree_path, queries, extra=()):
    text = "".join(json.dumps(q) + "\n" for q in queries)
    rc, out, err = run(["match", "--tree", tree_path] + list(extra) + ["-"], stdin=text.encode())
    return rc, json_lines(out), err


def matcher(rng):
    tags = make_tags(rng, 150)
    queries = make_queries(rng, tags, 120)

    tree = build_tree("default", tags)
    rc, got, err = answers(tree, queries)
    check("match: exit 0", rc == 0, err[-300:])
    compare_answers("match: answers follow the rule at the tree's default threshold (0.6)", tags, queries, got, 0.6)
    fallbacks = sum(1 for a in got if a.get("fallback"))
    zones = {a.get("zone") for a in got}
    check("match: the queries exercise fallbacks and every zone", 0 < fallbacks < len(got)
          and zones == {"far", "near", "inside"}, f"{fallbacks} fallbacks, zones {zones}")

    for tau in (0.0, 0.25, 1.2, 3.0):
        rc, got, err = answers(tree, queries, ["--threshold", str(tau)])
        compare_answers(f"match --threshold {tau}", tags, queries, got, tau)

    weights = (1.0, 0.5, 2.0)
    bands = {"far": (0.6, math.inf), "near": (0.25, 0.55), "inside": (-math.inf, 0.15)}
    tree = build_tree("tuned", tags, ["--weights", "1,0.5,2", "--threshold", "0.9", "--far-min", "0.6",
                                      "--near-min", "0.25", "--near-max", "0.55", "--inside-max", "0.15"])
    rc, got, err = answers(tree, queries)
    compare_answers("match: a tree with its own weights, bands and threshold", tags, queries, got, 0.9, weights,
                    bands)

    # The margin grows the box on every side: the same effector is far without it and near or inside with it.
    obj = {"center": [0.0, 0.0, 1.0], "size": [0.1, 0.1, 0.1]}
    effector = [0.0, 0.0, 1.0 + 0.09]
    plain = {"arm": tags[3]["arm"], "effector": effector, "object": obj}
    grown = {"arm": tags[3]["arm"], "effector": effector, "object": dict(obj, margin=0.05)}
    rc, got, _ = answers(build_tree("margin", tags), [plain, grown])
    check("match: the object's margin widens the zones",
          rc == 0 and [a.get("zone") for a in got] == ["far", "inside"], got)

    # A query identical to a tag's arm is answered at distance 0 by that tag when its cf is in the band.
    far_tag = next(t for t in tags if t["cf"] > 0.6)
    exact = {"arm": far_tag["arm"], "effector": [5.0, 5.0, 5.0], "object": obj}
    rc, got, _ = answers(build_tree("exact", tags), [exact])
    want = reference_answer(tags, exact, 0.6)
    check("match: a tag's own arm in its zone is found at distance 0",
          rc == 0 and got and got[0].get("distance") == 0.0 and got[0].get("clip") == want["clip"]
          and got[0].get("frame") == want["frame"] and got[0].get("fallback") is False, got)


# ------------------------------------------------------------------------------------------------ errors
# Failures exit non-zero and say what failed on stderr; nothing half-written on stdout.

def errors(rng):
    missing = os.path.join(WORK, "no-such-file.bin")
    rc, out, err = run(["decode", "--device", "cyberglove", missing])
    check("decode of a missing file exits 1 naming it", rc == 1 and missing in err and not out.strip(), (rc, err))

    rc, _, err = run(["decode", "--device", "handheld", missing])
    check("decode --device with an unknown device exits non-zero naming --device", rc != 0 and "--device" in err,
          (rc, err))

    rc, _, err = run(["decode", "--device", "cyberglove", "--sensors", "20", missing])
    check("decode --sensors other than 18 or 22 is refused", rc != 0 and "--sensors" in err, (rc, err))

    port = os.path.join(WORK, "no-such-tty")
    rc, _, err = run(["decode", "--device", "cyberglove", "--port", port, "--seconds", "1"])
    check("decode --port that never opens exits 1 naming the port", rc == 1 and port in err, (rc, err))

    rc, _, err = run(["decode", "--device", "gypsy", "--can", "--can-channels", "49", missing])
    check("decode --can-channels past 48 is refused", rc != 0 and "--can-channels" in err, (rc, err))

    tags = make_tags(rng, 20)
    tree = build_tree("errors", tags)
    good = {"arm": tags[1]["arm"], "effector": [0, 0, 3], "object": {"center": [0, 0, 1], "size": [0.1, 0.1, 0.1]}}
    cases = [
        ("a query without arm.forearm", {"arm": {"velocity": [1, 0, 0], "pole": [0, 1, 0]},
                                         "effector": [0, 0, 1], "object": good["object"]}, "arm.forearm"),
        ("a negative margin", dict(good, object=dict(good["object"], margin=-0.1)), "object.margin"),
        ("a margin that is not a number", dict(good, object=dict(good["object"], margin="wide")), "object.margin"),
        ("an effector of two numbers", dict(good, effector=[0, 0]), "effector"),
    ]
    for name, bad, field in cases:
        text = json.dumps(good) + "\n" + json.dumps(bad) + "\n"
        rc, out, err = run(["match", "--tree", tree, "-"], stdin=text.encode())
        check(f"match: {name} exits 1 naming line 2 and {field}",
              rc == 1 and field in err and "line 2" in err, (rc, err))
        check(f"match: {name}: the good line before it is answered", len(json_lines(out)) == 1, out)

    rc, _, err = run(["match", "--tree", tree, "-"], stdin=b"{not json\n")
    check("match: a line that is not JSON exits 1 naming line 1", rc == 1 and "line 1" in err, (rc, err))

    rc, _, err = run(["match", "--tree", os.path.join(WORK, "no-such.tree"), "-"], stdin=b"")
    check("match with a missing tree file exits 1", rc == 1 and "no-such.tree" in err, (rc, err))

    not_a_tree = write("not-a-tree", b"this is no tree file\n" * 10)
    rc, _, err = run(["match", "--tree", not_a_tree, "-"], stdin=b"")
    check("match with a file that is not a tree exits 1", rc == 1 and err.strip(), (rc, err))

    bad_tags = write("bad_tags.jsonl", json.dumps(tags[0]) + "\n" + json.dumps(dict(tags[1], cf="high")) + "\n")
    rc, _, err = run(["tree", "build", "--tags", bad_tags, "-o", os.path.join(WORK, "bad.tree")])
    check("tree build: a tag with a non-numeric cf exits 1 naming line 2 and cf",
          rc == 1 and "line 2" in err and "cf" in err, (rc, err))
    check("tree build: no tree written after a bad tag", not os.path.exists(os.path.join(WORK, "bad.tree")), "")

    rc, _, err = run(["no-such-command"])
    check("an unknown command exits non-zero", rc != 0 and err.strip(), (rc, err))


PARTS = {"cyberglove": cyberglove, "gypsy": gypsy, "matcher": matcher, "errors": errors}


def main():
    global GRASPCTL, WORK
    if len(sys.argv) != 3 or sys.argv[2] not in PARTS:
        sys.exit(__doc__)
    GRASPCTL = sys.argv[1]
    with tempfile.TemporaryDirectory(prefix="graspd-contracts-") as work:
        WORK = work
        PARTS[sys.argv[2]](random.Random(20261224))
    print(f"{sys.argv[2]}: {len(PASSED)} passed, {len(FAILED)} failed")
    sys.exit(1 if FAILED or not PASSED else 0)


if __name__ == "__main__":
    main()
