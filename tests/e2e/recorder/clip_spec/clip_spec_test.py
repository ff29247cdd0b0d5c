"""The clip format page as a specification: a second reader written from recorder/CLIP_FORMAT.md alone
(clip_spec_reader.py) must read what `graspctl clip info --json`, `clip export --csv` and `clip verify` read, and
recover what `clip recover` does byte for byte, on a sample of the bundled clips and on damaged copies of them
made here.

Usage: clip_spec_test.py --graspctl PATH --pb2-dir DIR --sessions data/sessions.tar.gz [--every N]
"""

import argparse
import json
import os
import random
import struct
import subprocess
import sys
import tarfile
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def parse_args():
    ap = argparse.ArgumentParser()
    ap.add_argument("--graspctl", required=True)
    ap.add_argument("--pb2-dir", required=True, help="where protoc --python_out wrote graspd/v1/clip_pb2.py")
    ap.add_argument("--sessions", required=True, help="data/sessions.tar.gz")
    ap.add_argument("--every", type=int, default=25, help="read every Nth bundled clip (1: all of them)")
    return ap.parse_args()


ARGS = parse_args()
sys.path.insert(0, ARGS.pb2_dir)
sys.path.insert(0, HERE)
from graspd.v1 import clip_pb2  # noqa: E402
import clip_spec_reader as spec  # noqa: E402

failures = []


def fail(what):
    failures.append(what)
    print("FAIL " + what, file=sys.stderr)


def graspctl(*args):
    p = subprocess.run([ARGS.graspctl, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=60)
    return p.returncode, p.stdout.decode(), p.stderr.decode()


def chunks_of(data):
    """(offset, end, type) of each chunk of a whole clip, the footer included."""
    out, p = [], spec.PREAMBLE
    while p < len(data):
        c, why = spec.chunk_test(data, p)
        assert c is not None, why
        out.append((c.offset, c.end, c.type))
        if c.type == 5:
            break
        p = c.end
    return out


def chunk(ctype, payload):
    return (struct.pack("<IB", len(payload), ctype) + payload +
            struct.pack("<I", spec.crc32c(payload, spec.crc32c(bytes([ctype])))))


def compare(path, expect_state=None):
    """One file read by both readers: info --json, export --csv and verify's exit status must agree."""
    data = open(path, "rb").read()
    scan = spec.read_clip(data, clip_pb2)
    name = os.path.basename(path)
    if expect_state and scan.state() != expect_state:
        fail("%s: the spec reader says %s, the case was made to be %s" % (name, scan.state(), expect_state))
    rc, out, err = graspctl("clip", "info", "--json", path)
    if scan.header is None:
        # No header: info prints no JSON, names the error and exits 1.
        offset, reason = scan.first_bad
        shown = reason[len("not a graspd clip: "):] if reason.startswith("not a graspd clip: ") else reason
        if rc != 1 or out or shown not in err or (offset != 0 and "offset %d: " % offset not in err):
            fail("%s: no header at %d (%s); graspctl info exit %d, stdout %r, stderr %r" %
                 (name, offset, reason, rc, out, err))
    else:
        want = spec.info_json(scan, path)
        got = json.loads(out) if out.strip() else {}
        if got != want:
            diff = {k: (want.get(k), got.get(k)) for k in sorted(set(want) | set(got)) if want.get(k) != got.get(k)}
            fail("%s: info --json differs (spec, graspctl): %s" % (name, diff))
        if rc != spec.info_exit_code(scan):
            fail("%s: info exits %d, the page says %d" % (name, rc, spec.info_exit_code(scan)))
        rc, out, err = graspctl("clip", "export", "--csv", path)
        if out != spec.export_csv(scan):
            a, b = spec.export_csv(scan).splitlines(), out.splitlines()
            first = next((i for i in range(min(len(a), len(b))) if a[i] != b[i]), min(len(a), len(b)))
            fail("%s: export --csv differs: %d lines (spec) against %d, first at line %d" %
                 (name, len(a), len(b), first))
        if rc != spec.info_exit_code(scan):
            fail("%s: export exits %d, the page says %d" % (name, rc, spec.info_exit_code(scan)))
    # Recovery: the same bytes, or the same refusal.
    want = spec.recover(data, clip_pb2)
    recovered = path + ".recovered"
    rc, out, err = graspctl("clip", "recover", path, "-o", recovered)
    if want is None:
        if rc != 1 or os.path.exists(recovered):
            fail("%s: the page has nothing to recover, graspctl recover exits %d: %s" % (name, rc, out + err))
    elif rc != 0 or not os.path.exists(recovered):
        fail("%s: graspctl recover exits %d: %s" % (name, rc, out + err))
    else:
        got = open(recovered, "rb").read()
        if got != want:
            first = next((i for i in range(min(len(got), len(want))) if got[i] != want[i]), min(len(got), len(want)))
            fail("%s: recovered clips differ: %d bytes (page) against %d, first at byte %d" %
                 (name, len(want), len(got), first))
        os.remove(recovered)
    rc, out, err = graspctl("clip", "verify", path)
    want_rc = 1 if scan.first_bad else 2 if scan.footer is None else 0
    if rc != want_rc:
        fail("%s: verify exits %d, the reader's state %s says %d (%s)" % (name, rc, scan.state(), want_rc, out + err))
    return scan


def damaged_copies(data, other, rng):
    """(name, bytes, the state the page gives it) for each kind of damage, made from one whole clip."""
    chunks = chunks_of(data)
    frames = [c for c in chunks if c[2] == 3]
    raws = [c for c in chunks if c[2] == 2]
    header, footer = chunks[0], chunks[-1]
    mid = frames[len(frames) // 2]
    mid_len = mid[1] - mid[0] - 9
    out = []
    out.append(("cut-mid-chunk", data[:mid[0] + 9 + mid_len // 2], "damaged"))
    flipped = bytearray(data)
    flipped[mid[0] + 5 + mid_len // 2] ^= 0x20
    out.append(("flipped-frame-byte", bytes(flipped), "damaged"))
    out.append(("garbage-after-trailer", data + bytes(rng.randrange(256) for _ in range(64)), "damaged"))
    out.append(("two-clips-joined", data + other, "damaged"))
    out.append(("clean-cut-no-footer", data[:footer[0]], "unfinished"))
    out.append(("header-only", data[:header[1]], "unfinished"))
    out.append(("cut-in-trailer", data[:-5], "damaged"))
    out.append(("preamble-only", data[:16], "damaged"))
    out.append(("version-2", data[:8] + struct.pack("<I", 2) + data[12:], "not-a-clip"))
    out.append(("flags-set", data[:12] + struct.pack("<I", 1) + data[16:], "not-a-clip"))
    out.append(("not-a-clip", b"#capture v1\n" + data[12:64], "not-a-clip"))
    longer = bytearray(data)
    struct.pack_into("<I", longer, mid[0], mid_len + 1)
    out.append(("length-plus-one", bytes(longer), "damaged"))
    typed = bytearray(data)
    typed[raws[len(raws) // 3][0] + 4] = 9
    out.append(("unknown-type", bytes(typed), "damaged"))
    garbage = bytes(rng.randrange(256) for _ in range(37))
    out.append(("garbage-between-chunks", data[:mid[0]] + garbage + data[mid[0]:], "damaged"))
    # The chunk before the footer bad: reading resumes at the footer, which is followed by the trailer's room.
    last = bytearray(data)
    last[chunks[-2][0] + 6] ^= 0x08
    out.append(("flipped-chunk-before-footer", bytes(last), "damaged"))
    # A whole, CRC-valid chunk inside garbage, followed by bytes that cannot start a chunk: the plausibility
    # condition passes it by, and reading resumes at the clip's own next chunk.
    decoy = chunk(2, data[raws[0][0] + 5:raws[0][1] - 4])
    out.append(("valid-chunk-in-garbage", data[:mid[0]] + garbage[:11] + decoy + b"\xff" * 12 + data[mid[0]:],
                "damaged"))
    # Chunks whose CRC checks but whose payload is not their record: an invalid tag, a string that is not UTF-8.
    out.append(("undecodable-frame", data[:mid[0]] + chunk(3, b"\xff\xff\xff\xff") + data[mid[0]:], "damaged"))
    out.append(("event-text-not-utf8", data[:mid[0]] + chunk(4, b"\x08\x03\x1a\x02\xc3\x28") + data[mid[0]:],
                "damaged"))
    out.append(("second-header", data[:mid[0]] + data[header[0]:header[1]] + data[mid[0]:], "damaged"))
    out.append(("frame-first", data[:16] + data[mid[0]:mid[1]] + data[header[0]:], "damaged"))
    # Footers re-encoded: one count wrong (bad, resynchronised from), a status outside the enum (read as it is).
    f = clip_pb2.ClipFooter()
    f.ParseFromString(data[footer[0] + 5:footer[1] - 4])
    for what, change, state in (("footer-frames-lie", lambda x: setattr(x, "frame_count", x.frame_count + 1),
                                 "damaged"),
                                ("footer-by-device-lie", lambda x: x.raw_count_by_device.append(0), "damaged"),
                                ("footer-payload-lie", lambda x: setattr(x, "payload_bytes", 1), "damaged"),
                                ("footer-status-7", lambda x: setattr(x, "status", 7), "unspecified"),
                                ("footer-times-differ", lambda x: setattr(x, "first_ns", x.first_ns - 1),
                                 "complete")):
        g = clip_pb2.ClipFooter()
        g.CopyFrom(f)
        change(g)
        out.append((what, data[:footer[0]] + chunk(5, g.SerializeToString()) + struct.pack("<Q", footer[0]) +
                    b"GCLPTAIL", state))
    # A take whose header starts before any of its chunks (the span's first_ns is the header's start_host_ns): the
    # header and the footer re-encoded, the rest as it was.
    h = clip_pb2.ClipHeader()
    h.ParseFromString(data[header[0] + 5:header[1] - 4])
    h.start_host_ns = f.first_ns - 5 * 10**9
    early = chunk(1, h.SerializeToString())
    g = clip_pb2.ClipFooter()
    g.CopyFrom(f)
    g.first_ns = h.start_host_ns
    g.payload_bytes = f.payload_bytes + len(early) - (header[1] - header[0])
    body = data[:16] + early + data[header[1]:footer[0]]
    out.append(("header-starts-first", body + chunk(5, g.SerializeToString()) + struct.pack("<Q", len(body)) +
                b"GCLPTAIL", "complete"))
    # Start-up copies, glove ones right after the header (the header saying so in its ClipStartup) and an
    # exoskeleton one after the first frames, a raw chunk of a device outside ClipDevice, and a frame later than
    # anything else: written as a whole clip, its footer the page's index.
    h = clip_pb2.ClipHeader()
    h.ParseFromString(data[header[0] + 5:header[1] - 4])
    st = h.startup.add()
    st.device, st.chunks, st.bytes, st.first_ns, st.live_ns = 1, 3, 9, f.first_ns - 3 * 10**9, f.first_ns - 10**9
    st.dropped_chunks, st.dropped_bytes = 1, 40

    def raw(device, direction, host_ns, payload, startup=True):
        r = clip_pb2.RawChunk()
        r.device, r.direction, r.host_ns, r.data, r.startup = device, direction, host_ns, payload, startup
        return chunk(2, r.SerializeToString())

    glove = (raw(1, 2, st.first_ns, b"\x03") + raw(1, 1, st.first_ns + 5 * 10**6, b"?G\r\n1234") +
             raw(1, 2, st.first_ns + 9 * 10**6, b"S"))
    later = clip_pb2.ClipFrame()
    later.ParseFromString(data[frames[-1][0] + 5:frames[-1][1] - 4])
    later.t_ns = f.last_ns + 10 * 10**9
    body = (data[:16] + chunk(1, h.SerializeToString()) + glove + data[header[1]:frames[3][0]] +
            raw(2, 2, st.first_ns - 7, b"\x00\x01") + raw(7, 1, f.first_ns + 1, b"odd", startup=False) +
            data[frames[3][0]:footer[0]] + chunk(3, later.SerializeToString()))
    g = spec.index_footer(spec.read_clip(body, clip_pb2), clip_pb2)
    g.status = 1
    out.append(("startup-and-odd-device", spec.close(body, g), "complete"))
    # Damage, then a cut without a footer: the reader resynchronises, then the file ends after a chunk.
    out.append(("flip-then-no-footer", bytes(flipped[:footer[0]]), "damaged"))
    # Random single flips anywhere after the preamble.
    for i in range(4):
        at = rng.randrange(16, len(data))
        f2 = bytearray(data)
        f2[at] ^= 1 << rng.randrange(8)
        out.append(("random-flip-%d-at-%d" % (i, at), bytes(f2), None))
    return out


def with_margin(data, margin):
    """The clip with its header's object_margin_m set (the rest of the file as it was)."""
    header = chunks_of(data)[0]
    h = clip_pb2.ClipHeader()
    h.ParseFromString(data[header[0] + 5:header[1] - 4])
    h.object_margin_m = margin
    return data[:16] + chunk(1, h.SerializeToString()) + data[header[1]:]


def main():
    work = tempfile.mkdtemp(prefix="graspd-clip-spec-")
    with tarfile.open(ARGS.sessions) as tar:
        members = sorted((m for m in tar.getmembers() if m.name.endswith(".clip")), key=lambda m: m.name)
        sample = members[::ARGS.every]
        for m in sample:
            tar.extract(m, work)
    paths = [os.path.join(work, m.name) for m in sample]
    for path in paths:
        compare(path, "complete")
    print("%d bundled clips read alike" % len(paths))

    rng = random.Random(21)
    damaged = os.path.join(work, "damaged")
    os.mkdir(damaged)
    cases = 0
    for i, path in enumerate(paths[:2]):
        data = open(path, "rb").read()
        other = open(paths[(i + 1) % len(paths)], "rb").read()
        for name, copy, state in damaged_copies(data, other, rng):
            out = os.path.join(damaged, "%d-%s.clip" % (i, name))
            open(out, "wb").write(copy)
            compare(out, state)
            cases += 1
    print("%d damaged copies read alike" % cases)

    # The margin: one behaviour for every command. The header is a bad chunk, the clip has no header, and info,
    # verify, export and eval all refuse it naming the file, offset 16 and object_margin_m.
    data = open(paths[0], "rb").read()
    for margin, shown in ((-0.1, "-0.1"), (float("nan"), "nan"), (float("inf"), "inf")):
        folder = os.path.join(work, "margin-%s" % shown)
        os.mkdir(folder)
        path = os.path.join(folder, os.path.basename(paths[0]))
        open(path, "wb").write(with_margin(data, margin))
        scan = compare(path, "damaged")
        why = "offset 16: header chunk: object_margin_m is %s, not a finite number >= 0" % shown
        if scan.first_bad != (16, why[len("offset 16: "):]):
            fail("margin %s: the spec reader says %s" % (shown, scan.first_bad))
        for command in (("clip", "info", path), ("clip", "verify", path), ("clip", "export", "--csv", path),
                        ("eval", "--holdout", "trial", "--clips", folder)):
            rc, out, err = graspctl(*command)
            if rc == 0 or why not in out + err or path not in out + err:
                fail("margin %s: graspctl %s exits %d without naming %r: %s" % (shown, " ".join(command[:2]), rc,
                                                                                 why, (out + err)[-400:]))
    margin0 = os.path.join(work, "margin0.clip")
    open(margin0, "wb").write(with_margin(data, -0.0))
    compare(margin0, "complete")

    if failures:
        print("%d disagreements between the page's reader and graspctl" % len(failures), file=sys.stderr)
        return 1
    subprocess.run(["rm", "-rf", work], check=False)
    print("the page's reader and graspctl agree")
    return 0


if __name__ == "__main__":
    sys.exit(main())
