"""A second clip reader, written from recorder/CLIP_FORMAT.md ("Reading a clip") and clip.proto alone.

It shares no code with graspd's C++ reader: its own CRC32C, the records decoded by Python protobuf modules that
protoc generates from clip.proto. read_clip() gives what the page says a reader finds; info_json() and
export_csv() what the page says `graspctl clip info --json` and `clip export --csv` report from it; recover() the
clip the page says recovery writes.
"""

import struct

CAP = 16 * 1024 * 1024
CHUNK_OVERHEAD = 9
PREAMBLE = 16
TRAILER = 16
TYPE_NAMES = {1: "header", 2: "raw", 3: "frame", 4: "event", 5: "footer"}
STATUS_NAMES = {1: "complete", 2: "incomplete", 3: "failed"}
EVENT_NAMES = {1: "start", 2: "stop", 3: "note", 4: "device_lost", 5: "device_back", 6: "gap", 7: "failed",
               8: "incomplete", 9: "recovered"}
TO_DEVICE = 2
INDEX_STRIDE = 256


def _crc_table():
    table = []
    for n in range(256):
        c = n
        for _ in range(8):
            c = (c >> 1) ^ 0x82F63B78 if c & 1 else c >> 1
        table.append(c)
    return table


_TABLE = _crc_table()


def crc32c(data, crc=0):
    """Castagnoli CRC, reflected polynomial 0x82F63B78, initial and final XOR 0xFFFFFFFF."""
    c = crc ^ 0xFFFFFFFF
    table = _TABLE
    for b in data:
        c = table[(c ^ b) & 0xFF] ^ (c >> 8)
    return c ^ 0xFFFFFFFF


assert crc32c(b"123456789") == 0xE3069283


def _u32(data, at):
    return struct.unpack_from("<I", data, at)[0]


def _u64(data, at):
    return struct.unpack_from("<Q", data, at)[0]


class Chunk:
    def __init__(self, offset, ctype, payload):
        self.offset = offset
        self.type = ctype
        self.payload = payload

    @property
    def end(self):
        return self.offset + len(self.payload) + CHUNK_OVERHEAD


def chunk_test(data, p):
    """Rule 2: (Chunk, None) or (None, reason)."""
    size = len(data)
    left = size - p
    if left < CHUNK_OVERHEAD:
        return None, "truncated chunk: %d bytes left, a chunk needs at least 9" % left
    length = _u32(data, p)
    if length > CAP:
        return None, "chunk length %d exceeds the 16777216-byte cap" % length
    if length + CHUNK_OVERHEAD > left:
        return None, "truncated chunk: needs %d bytes, %d left in the file" % (length + CHUNK_OVERHEAD, left)
    ctype = data[p + 4]
    if ctype not in TYPE_NAMES:
        return None, "unknown chunk type %d" % ctype
    payload = data[p + 5:p + 5 + length]
    stored = _u32(data, p + 5 + length)
    computed = crc32c(payload, crc32c(bytes([ctype])))
    if stored != computed:
        return None, "CRC32C mismatch in %s chunk: stored 0x%08x, computed 0x%08x" % (TYPE_NAMES[ctype], stored,
                                                                                        computed)
    return Chunk(p, ctype, payload), None


def plausible(data, p):
    size = len(data)
    if p > size or size - p < CHUNK_OVERHEAD:
        return False
    length = _u32(data, p)
    return length <= CAP and p + CHUNK_OVERHEAD + length <= size and data[p + 4] in TYPE_NAMES


def resync(data, bad):
    """Rule 4: the offset where reading resumes after a bad chunk at `bad` (the file's size when none)."""
    size = len(data)
    p = bad + 1
    while p + CHUNK_OVERHEAD <= size:
        if plausible(data, p):
            q = p + CHUNK_OVERHEAD + _u32(data, p)
            if q == size or size - q == TRAILER or plausible(data, q):
                chunk, _ = chunk_test(data, p)
                if chunk is not None:
                    return p
        p += 1
    return size


def trailer_problem(data, footer_end, footer_offset):
    left = len(data) - footer_end
    if left < TRAILER:
        return "after the footer: %d bytes where the 16-byte trailer should end the file" % left
    if data[footer_end + 8:footer_end + 16] != b"GCLPTAIL":
        return 'trailer magic "GCLPTAIL" missing after the footer'
    said = _u64(data, footer_end)
    if said != footer_offset:
        return "trailer points at offset %d, the footer is at %d" % (said, footer_offset)
    return None


class Scan:
    def __init__(self, size):
        self.size = size
        self.header = None
        self.footer = None
        self.first_bad = None  # (offset, reason)
        self.skipped = []      # dicts: offset, bytes, reason, frames_before
        self.frames = []
        self.events = []
        self.chunk_count = 0
        self.payload_bytes = 0
        self.raw_count = 0
        self.raw_by_device = [0, 0, 0]
        self.startup_count = 0
        self.event_count = 0
        self.event_offsets = []
        self.frame_index = []  # (t_ns, offset) of the 1st, 257th, ... frame
        self.good_end = PREAMBLE  # just past the last chunk read before the footer
        self.first_ns = None
        self.last_ns = None
        self.startup = {}      # device → counts of its start-up copies

    def note_time(self, t):
        self.first_ns = t if self.first_ns is None else min(self.first_ns, t)
        self.last_ns = t if self.last_ns is None else max(self.last_ns, t)

    @property
    def frame_count(self):
        return len(self.frames)

    def state(self):
        if self.header is None:
            return "not-a-clip" if self.first_bad and self.first_bad[0] == 0 else "damaged"
        if self.first_bad:
            return "damaged"
        if self.footer is not None:
            return STATUS_NAMES.get(self.footer.status, "unspecified")
        return "unfinished"


class Reader:
    def __init__(self, data, pb):
        self.data = data
        self.pb = pb
        self.scan = Scan(len(data))

    def decode(self, chunk, name):
        message = getattr(self.pb, name)()
        try:
            message.ParseFromString(chunk.payload)
        except Exception:  # protobuf's DecodeError; the backend decides which class
            return None, "%s chunk payload (%d bytes) does not parse as graspd.v1.%s" % (
                TYPE_NAMES[chunk.type], len(chunk.payload), name)
        return message, None

    def record_test(self, chunk):
        """Rule 3 for every type but the footer: None when the chunk is read, else the reason."""
        s = self.scan
        if s.header is None and chunk.type != 1:
            return "first chunk is a %s chunk; a clip starts with its header" % TYPE_NAMES[chunk.type]
        if chunk.type == 1:
            if s.header is not None:
                return "a second header chunk"
            h, why = self.decode(chunk, "ClipHeader")
            if why:
                return why
            m = h.object_margin_m
            if not (m == m and m not in (float("inf"), float("-inf")) and m >= 0):
                return "header chunk: object_margin_m is %g, not a finite number >= 0" % m
            s.header = h
            s.note_time(h.start_host_ns)
        elif chunk.type == 2:
            r, why = self.decode(chunk, "RawChunk")
            if why:
                return why
            s.raw_count += 1
            if 0 <= r.device < 3:
                s.raw_by_device[r.device] += 1
            if r.startup:
                s.startup_count += 1
                st = s.startup.setdefault(r.device, {"to": 0, "from": 0, "bytes_to": 0, "bytes_from": 0,
                                                     "first_ns": r.host_ns, "last_ns": r.host_ns})
                way = "to" if r.direction == TO_DEVICE else "from"
                st[way] += 1
                st["bytes_" + way] += len(r.data)
                st["first_ns"] = min(st["first_ns"], r.host_ns)
                st["last_ns"] = max(st["last_ns"], r.host_ns)
            else:
                s.note_time(r.host_ns)
        elif chunk.type == 3:
            f, why = self.decode(chunk, "ClipFrame")
            if why:
                return why
            if len(s.frames) % INDEX_STRIDE == 0:
                s.frame_index.append((f.t_ns, chunk.offset))
            s.frames.append(f)
            s.note_time(f.t_ns)
        elif chunk.type == 4:
            e, why = self.decode(chunk, "TrialEvent")
            if why:
                return why
            s.event_count += 1
            s.event_offsets.append(chunk.offset)
            s.events.append(e)
            s.note_time(e.host_ns)
        s.chunk_count += 1
        s.payload_bytes += len(chunk.payload)
        s.good_end = chunk.end
        return None

    def keep_footer(self, chunk, footer):
        s = self.scan
        s.footer = footer
        s.clip_end = clip_end = chunk.end + TRAILER
        if clip_end < s.size:
            self.skip(clip_end, s.size, "%d bytes after the trailer" % (s.size - clip_end))

    def skip(self, start, end, reason):
        self.scan.skipped.append({"offset": start, "bytes": end - start, "reason": reason,
                                  "frames_before": self.scan.frame_count})

    def footer_test(self, chunk, damaged):
        """Rule 5: True when the footer is kept, else the reason."""
        footer, why = self.decode(chunk, "ClipFooter")
        if why:
            return why
        s = self.scan
        if not damaged:
            for said, held, what in ((footer.chunk_count, s.chunk_count, "chunks"),
                                     (footer.raw_count, s.raw_count, "raw chunks"),
                                     (list(footer.raw_count_by_device), s.raw_by_device, "by device"),
                                     (footer.frame_count, s.frame_count, "frames"),
                                     (footer.event_count, s.event_count, "events"),
                                     (footer.startup_count, s.startup_count, "start-up copies"),
                                     (footer.payload_bytes, s.payload_bytes, "payload bytes")):
                if said == held:
                    continue
                if what == "by device":
                    return "footer says [%s] raw chunks by device, the file holds [%s]" % (
                        ", ".join(map(str, said)), ", ".join(map(str, held)))
                return "footer says %d %s, the file holds %d" % (said, what, held)
        problem = trailer_problem(self.data, chunk.end, chunk.offset)
        if problem:
            return "footer not closing the file: " + problem
        self.keep_footer(chunk, footer)
        return True

    def test(self, p, damaged):
        """Rules 2, 3 and 5 at p: ("read", chunk) | ("footer", chunk) | ("bad", reason)."""
        chunk, why = chunk_test(self.data, p)
        if chunk is None:
            return "bad", why
        if chunk.type == 5 and (damaged or self.scan.header is not None):
            kept = self.footer_test(chunk, damaged)
            return ("footer", chunk) if kept is True else ("bad", kept)
        why = self.record_test(chunk)
        return ("bad", why) if why else ("read", chunk)

    def read(self):
        s = self.scan
        data = self.data
        size = len(data)
        if size < PREAMBLE:
            s.first_bad = (0, "file is %d bytes, shorter than the 16-byte clip preamble" % size)
            return s
        if data[:8] != b"GRASPCLP":
            s.first_bad = (0, 'not a graspd clip: the file does not start with "GRASPCLP"')
            return s
        version, flags = _u32(data, 8), _u32(data, 12)
        if version != 1:
            s.first_bad = (0, "clip container version %d is not supported (this reader knows 1)" % version)
            return s
        if flags != 0:
            s.first_bad = (0, "clip preamble flags 0x%08x are unknown (this reader knows 0)" % flags)
            return s
        if size == PREAMBLE:
            s.first_bad = (PREAMBLE, "no header chunk: the clip ends after its preamble")
            return s
        p = PREAMBLE
        damaged = False
        while p < size:
            what, got = self.test(p, damaged)
            if what == "footer":
                break
            if what == "read":
                p = got.end
                continue
            if s.header is None:  # a bad first chunk: no header, nothing else is read
                s.first_bad = (p, got)
                return s
            damaged = True
            reason = got
            while True:
                nxt = resync(data, p)
                self.skip(p, nxt, reason)
                p = nxt
                if p >= size:
                    break
                what, got = self.test(p, damaged)
                if what == "bad":
                    reason = got
                    continue
                break
            if p >= size or what == "footer":
                break
            p = got.end
        if s.skipped:
            s.first_bad = (s.skipped[0]["offset"], s.skipped[0]["reason"])
        return s


def read_clip(data, pb):
    return Reader(bytes(data), pb).read()


def info_json(scan, file):
    """What the page says `graspctl clip info --json FILE` prints for a clip with a header."""
    h = scan.header
    times = scan.footer if scan.footer is not None else scan
    j = {"file": file, "state": scan.state(), "frames": scan.frame_count,
         "duration_s": (times.last_ns - times.first_ns) / 1e9,
         "trial_id": h.trial_id, "angle_deg": h.angle_deg, "attempt": h.attempt,
         "bytes": scan.size, "chunks": scan.chunk_count, "raw": scan.raw_count,
         "raw_cyberglove": scan.raw_by_device[1], "raw_gypsy": scan.raw_by_device[2],
         "raw_startup": scan.startup_count, "events": scan.event_count,
         "first_ns": scan.first_ns, "last_ns": scan.last_ns,
         "subject_id": h.subject_id, "session_id": h.session_id, "object_name": h.object_name,
         "software_version": h.software_version,
         "event_list": [{"kind": EVENT_NAMES.get(e.kind, "unspecified"), "host_ns": e.host_ns, "text": e.text}
                        for e in scan.events]}
    if scan.footer is not None:
        j["status_text"] = scan.footer.status_text
    if scan.first_bad:
        j["first_bad"] = {"offset": scan.first_bad[0], "reason": scan.first_bad[1]}
    if scan.skipped:
        j["skipped"] = [dict(r) for r in scan.skipped]
        j["frames_after_damage"] = scan.frame_count - scan.skipped[0]["frames_before"]
    startup = []
    for device in (1, 2):
        st = scan.startup.get(device)
        if not st:
            continue
        d = {"device": {1: "cyberglove", 2: "gypsy"}[device], "chunks": st["to"] + st["from"],
             "chunks_to_device": st["to"], "chunks_from_device": st["from"], "bytes_to_device": st["bytes_to"],
             "bytes_from_device": st["bytes_from"], "first_ns": st["first_ns"], "last_ns": st["last_ns"],
             "before_take_s": (h.start_host_ns - st["last_ns"]) / 1e9}
        said = [x for x in h.startup if x.device == device]
        if said:
            d.update(live_ns=said[0].live_ns, dropped_chunks=said[0].dropped_chunks,
                     dropped_bytes=said[0].dropped_bytes)
        startup.append(d)
    j["startup"] = startup
    return j


def info_exit_code(scan):
    return 1 if scan.first_bad else 0


def export_csv(scan):
    """What the page says `graspctl clip export --csv` writes."""
    frames = scan.frames
    sensors = len(frames[0].hand_rad) if frames else 0
    cols = ["t_ns"]
    for joint in ("shoulder", "elbow", "wrist"):
        cols += ["%s_%s" % (joint, a) for a in "xyz"]
    for f in range(5):
        cols += ["fingertip%d_%s" % (f, a) for a in "xyz"]
    for p in range(3):
        cols += ["palm%d_%s" % (p, a) for a in "xyz"]
    cols += ["hand_rad%d" % s for s in range(sensors)] + ["cf", "stale"]
    lines = [",".join(cols)]

    def values(v, n):
        return ["%.9g" % v[i] if i < len(v) else "" for i in range(n)]

    for f in frames:
        row = [str(f.t_ns)] + values(f.shoulder, 3) + values(f.elbow, 3) + values(f.wrist, 3)
        row += values(f.fingertips, 15) + values(f.palm, 9) + values(f.hand_rad, sensors)
        row += ["%.9g" % f.cf, "1" if f.stale else "0"]
        lines.append(",".join(row))
    return "\n".join(lines) + "\n"


def recover(data, pb):
    """Rule 8: the recovered clip's bytes, or None when the page says there is nothing to recover."""
    data = bytes(data)
    scan = read_clip(data, pb)
    if scan.header is None or (scan.footer is not None and not scan.skipped):
        return None
    if scan.footer is not None and len(scan.skipped) == 1 and scan.skipped[0]["offset"] == scan.clip_end:
        return data[:scan.clip_end]
    kept, pos = bytearray(), 0
    for r in scan.skipped:
        if r["offset"] >= scan.good_end:
            break
        kept += data[pos:r["offset"]]
        pos = r["offset"] + r["bytes"]
    if pos < scan.good_end:
        kept += data[pos:scan.good_end]
    kept = bytes(kept)
    why = "; ".join("skipped %d bytes at offset %d (%s)" % (r["bytes"], r["offset"], r["reason"])
                    for r in scan.skipped) or "the recording stopped without a footer"
    text = "recovered: kept %d bytes (%d frames), dropped %d bytes; %s" % (len(kept), scan.frame_count,
                                                                          len(data) - len(kept), why)
    ix = read_clip(kept, pb)
    event = pb.TrialEvent()
    event.kind = 9
    event.host_ns = ix.last_ns
    event.text = text
    payload = event.SerializeToString()
    f = index_footer(ix, pb)
    f.status = 2
    f.status_text = text
    f.chunk_count += 1
    f.event_count += 1
    f.event_offsets.append(len(kept))
    f.payload_bytes += len(payload)
    return close(kept + _chunk(4, payload), f)


def index_footer(scan, pb):
    """Rule 6: the rebuilt index of a scan as a ClipFooter (status unset)."""
    f = pb.ClipFooter()
    f.chunk_count = scan.chunk_count
    f.raw_count = scan.raw_count
    f.frame_count = scan.frame_count
    f.event_count = scan.event_count
    f.first_ns = scan.first_ns
    f.last_ns = scan.last_ns
    f.header_offset = PREAMBLE
    f.event_offsets.extend(scan.event_offsets)
    for t_ns, offset in scan.frame_index:
        e = f.frame_index.add()
        e.t_ns = t_ns
        e.offset = offset
    f.raw_count_by_device.extend(scan.raw_by_device)
    f.payload_bytes = scan.payload_bytes
    f.startup_count = scan.startup_count
    return f


def close(body, footer):
    """A clip's chunks closed by `footer` and the trailer."""
    return body + _chunk(5, footer.SerializeToString()) + struct.pack("<Q", len(body)) + b"GCLPTAIL"


def _chunk(ctype, payload):
    return (struct.pack("<IB", len(payload), ctype) + payload +
            struct.pack("<I", crc32c(payload, crc32c(bytes([ctype])))))
