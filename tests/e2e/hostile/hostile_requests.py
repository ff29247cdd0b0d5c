#!/usr/bin/python3
"""hostile_requests.py: graspd against hostile and careless clients, from outside (a client apart from graspd's C++).

Starts `graspctl emulate subject` on two ptys and graspd on them (a small move tree loaded, an object set), keeps one
healthy prediction subscriber reading (a process of its own), and then runs these cases, each checking graspd's answer:

  subject_dev_zero      SessionStart.subject = /dev/zero, /dev/urandom: refused at once, nothing read
  fifo                  LoadTree and SessionStart.subject naming a FIFO: answered at once; a new client gets its
                        Hello meanwhile
  huge_name             SetObject with a 1,000,000-byte name: ERROR_INVALID_ARGUMENT naming the field and the cap;
                        GetStatus answered after it on the Unix socket and TCP
  nul_path              LoadTree("<tree>\\0/../../etc/shadow"): refused naming the NUL; the loaded tree stays
  pipelined_unix/_tcp   50,000 GetStatus pipelined, nothing read for longer than server.frame_timeout_ms (but within
                        the grace): every reply, in order, no Error
  unread_unix/_tcp      the same, away past server.slow_client_grace_ms: replies, then Error SLOW_CONSUMER, then
                        the close
  empty_name            SetObject with no name: refused
  newline_id            SessionStart.session_id "bad\\nname": refused, no directory made, no forged log line
  hello_token           Hello over TCP with no token configured: token_required false
  slow_subscriber       a DISCONNECT_WHEN_SLOW subscriber away past the close linger (2 s): reads its events, then
                        Error SLOW_CONSUMER, then the close
  tree_errors           LoadTree of a missing file, a directory, a FIFO and a symlink: one answer for all

Throughout, the healthy subscriber must see no gap over 100 ms between predictions, and graspd's VmRSS must not
grow by more than 10 MiB. The long cases run at once, on threads of their own; the whole run is bounded (about
15 s). Exit 0 when every case held; otherwise each failure is printed with what was seen.
"""
import argparse
import os
import resource
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time
import traceback

MAX_FRAME_BYTES = 1 << 20
FRAME_TIMEOUT_MS = 500     # server.frame_timeout_ms for this run: the pipelined clients stay away longer
GRACE_MS = 4000            # server.slow_client_grace_ms for this run
MAX_GAP_S = 0.100
MAX_RSS_GROWTH_KIB = 10 * 1024
# graspd's address space in this run: a graspd that reads a device without bound fails here, not on the host.
ADDRESS_SPACE_BYTES = 2 << 30


def bounded_address_space():
    resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE_BYTES, ADDRESS_SPACE_BYTES))


def varint(value):
    out = bytearray()
    while value >= 0x80:
        out.append((value & 0x7F) | 0x80)
        value >>= 7
    out.append(value)
    return bytes(out)


class Conn:
    """One client connection: framed sends, reads bounded by a deadline."""

    def __init__(self, pb2, address, rcvbuf=0):
        self.pb2 = pb2
        if isinstance(address, tuple):
            self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        else:
            self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        if rcvbuf:
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
        self.sock.settimeout(5)
        self.sock.connect(address)
        self.buf = bytearray()
        self.next_id = 1

    def close(self):
        try:
            self.sock.close()
        except OSError:
            pass

    def frame(self, message):
        body = message.SerializeToString()
        return varint(len(body)) + body

    def send(self, message):
        if message.request_id == 0:
            message.request_id = self.next_id
            self.next_id += 1
        self.sock.sendall(self.frame(message))
        return message.request_id

    def read(self, timeout=5.0):
        """The next ServerMessage, or 'eof', or 'timeout'."""
        deadline = time.monotonic() + timeout
        while True:
            length, shift, i, whole = 0, 0, 0, False
            while i < len(self.buf):
                byte = self.buf[i]
                length |= (byte & 0x7F) << shift
                shift += 7
                i += 1
                if not byte & 0x80:
                    whole = True
                    break
            if whole and len(self.buf) >= i + length:
                m = self.pb2.ServerMessage()
                m.ParseFromString(bytes(self.buf[i:i + length]))
                del self.buf[:i + length]
                return m
            left = deadline - time.monotonic()
            if left <= 0:
                return "timeout"
            self.sock.settimeout(left)
            try:
                chunk = self.sock.recv(1 << 20)
            except socket.timeout:
                return "timeout"
            except ConnectionResetError:
                return "eof"
            if not chunk:
                return "eof"
            self.buf += chunk

    def hello(self):
        m = self.read()
        assert not isinstance(m, str) and m.WhichOneof("body") == "hello", "no Hello: %r" % (m,)
        return m.hello

    def request(self, message, timeout=5.0):
        """Sends and waits for the Reply with its id (events skipped)."""
        rid = self.send(message)
        deadline = time.monotonic() + timeout
        while True:
            m = self.read(max(0.0, deadline - time.monotonic()))
            if isinstance(m, str):
                return m
            kind = m.WhichOneof("body")
            if kind == "error":
                return m
            if kind == "reply" and m.reply.request_id == rid:
                return m.reply


def rss_kib(pid, key="VmRSS"):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1])
    return 0


class Rig:
    def __init__(self, args, pb2):
        self.args = args
        self.pb2 = pb2
        self.work = tempfile.mkdtemp(prefix="graspd-hostile-")
        self.children = []
        self.sock_path = os.path.join(self.work, "graspd.sock")
        self.clips = os.path.join(self.work, "clips")
        self.tree = os.path.join(self.work, "tree.gmt")

    def start(self):
        a = self.args
        src = a.source
        subprocess.run([a.graspctl, "tree", "build", "--tags", os.path.join(src, "tests/fixtures/matcher/tags_small.jsonl"),
                        "-o", self.tree], check=True, stdout=subprocess.DEVNULL)
        ptys = open(os.path.join(self.work, "ptys"), "w+")
        emu_log = open(os.path.join(self.work, "emulator.log"), "w")
        self.children.append(subprocess.Popen(
            [a.graspctl, "emulate", "subject", "--subject", os.path.join(src, "tests/fixtures/subjects/S01.toml"),
             "--loop", "--realtime-priority", "20"], stdout=ptys, stderr=emu_log))
        lines = wait_for(lambda: [l for l in open(ptys.name).read().splitlines() if l.strip()], 5, lambda v: len(v) >= 2)
        found = dict(l.split()[:2] for l in lines)
        probe = socket.socket()
        probe.bind(("127.0.0.1", 0))
        self.tcp_port = probe.getsockname()[1]
        probe.close()
        config = os.path.join(self.work, "graspd.toml")
        with open(config, "w") as f:
            f.write("""[server]
name = "graspd-hostile"
send_buffer_bytes = 65536
slow_client_grace_ms = %d
frame_timeout_ms = %d
[listen.unix]
path = "%s"
group = ""
[listen.tcp]
address = "127.0.0.1"
port = %d
[files]
subject = "%s"
[recorder]
clips_dir = "%s"
[[device]]
name = "glove"
kind = "cyberglove"
path = "%s"
[[device]]
name = "exo"
kind = "gypsy"
path = "%s"
""" % (GRACE_MS, FRAME_TIMEOUT_MS, self.sock_path, self.tcp_port, os.path.join(src, "tests/fixtures/subjects/S01.toml"),
                self.clips, found["glove"], found["exo"]))
        self.log = os.path.join(self.work, "graspd.log")
        self.graspd = subprocess.Popen([a.graspd, "--config", config], stdout=open(self.log, "w"), stderr=subprocess.STDOUT,
                                       preexec_fn=bounded_address_space)
        self.children.append(self.graspd)
        wait_for(lambda: os.path.exists(self.sock_path), 10, bool)
        c = self.unix()
        c.hello()
        m = self.pb2.ClientMessage()
        m.load_tree.path = self.tree
        r = c.request(m)
        assert not isinstance(r, str) and r.ok, "tree load: %r" % (r,)
        m = self.pb2.ClientMessage()
        m.set_object.name = "box-60mm"
        m.set_object.center.x, m.set_object.center.y, m.set_object.center.z = 0.12, -0.40, 1.15
        m.set_object.size.x, m.set_object.size.y, m.set_object.size.z = 0.06, 0.06, 0.12
        m.set_object.margin_m = 0.10
        r = c.request(m)
        assert not isinstance(r, str) and r.ok, "set object: %r" % (r,)
        self.tree_version = self.status(c).tree_version
        c.close()

    def unix(self, rcvbuf=0):
        return Conn(self.pb2, self.sock_path, rcvbuf)

    def tcp(self, rcvbuf=0):
        return Conn(self.pb2, ("127.0.0.1", self.tcp_port), rcvbuf)

    def status(self, c, timeout=2.0):
        m = self.pb2.ClientMessage()
        m.get_status.SetInParent()
        r = c.request(m, timeout)
        assert not isinstance(r, str) and r.ok, "GetStatus: %r" % (r,)
        return r.status

    def stop(self):
        for p in reversed(self.children):
            if p.poll() is None:
                p.terminate()
                try:
                    p.wait(5)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()

    def cleanup(self):
        shutil.rmtree(self.work, ignore_errors=True)


def wait_for(get, timeout, ok):
    deadline = time.monotonic() + timeout
    while True:
        v = get()
        if ok(v):
            return v
        if time.monotonic() > deadline:
            raise AssertionError("not within %.1f s: %r" % (timeout, v))
        time.sleep(0.02)


def subscriber_main(pb2, sock_path):
    """The healthy subscriber, a process of its own (no lock shared with the hostile clients): reads predictions;
    between "measure" and "stop" on stdin it keeps the longest gap between two, then prints its figures."""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(20))  # a lab's client, not the host's build load
    except (PermissionError, OSError, AttributeError):
        pass
    conn = Conn(pb2, sock_path)
    conn.hello()
    m = pb2.ClientMessage()
    m.subscribe.streams.append(pb2.STREAM_PREDICTIONS)
    m.subscribe.policy = pb2.QUEUE_DROP_OLDEST
    m.subscribe.queue_size = 64
    conn.send(m)
    state = {"measuring": False, "stop": False}

    def control():
        for line in sys.stdin:
            state[line.strip()] = True
            if line.strip() == "measure":
                state["measuring"] = True
        state["stop"] = True

    threading.Thread(target=control, daemon=True).start()
    count, measured, dropped, longest, longest_at, last, failure = 0, 0, 0, 0.0, 0, None, ""
    while not state["stop"]:
        r = conn.read(0.5)
        now = time.monotonic()
        if isinstance(r, str):
            if state["measuring"] and now - (last or now) > MAX_GAP_S:
                failure = failure or "read: %s" % r
            continue
        kind = r.WhichOneof("body")
        if kind == "error":
            failure = "an Error: %s" % r.error
            break
        if kind != "prediction":
            continue
        if state["measuring"]:
            if measured > 0 and now - last > longest:
                longest, longest_at = now - last, measured
            dropped += r.prediction.dropped_before
            measured += 1
        last = now
        count += 1
        if count == 20:
            print("flowing", flush=True)
    print("%d %d %.6f %d %s" % (measured, dropped, longest, longest_at, failure or "-"), flush=True)
    return 0


class Subscriber:
    def __init__(self, rig):
        self.proc = subprocess.Popen([sys.executable, os.path.abspath(__file__), "--subscriber", rig.sock_path,
                                      "--pb2-dir", rig.args.pb2_dir], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     text=True)
        rig.children.append(self.proc)
        line = self.proc.stdout.readline().strip()
        assert line == "flowing", "the healthy subscriber got no predictions (%r)" % line

    def measure(self):
        self.proc.stdin.write("measure\n")
        self.proc.stdin.flush()

    def finish(self):
        self.proc.stdin.close()
        out = self.proc.stdout.readline().split(maxsplit=4)
        self.proc.wait(5)
        self.count, self.dropped, self.longest, self.longest_at = int(out[0]), int(out[1]), float(out[2]), int(out[3])
        self.failure = "" if out[4].strip() == "-" else "the healthy subscriber: " + out[4].strip()


# ---- the cases -------------------------------------------------------------------------------------------------

def expect_invalid(reply, field, what):
    assert not isinstance(reply, str), "%s: no reply (%s)" % (what, reply)
    assert reply.WhichOneof("result") == "error", "%s: accepted: %s" % (what, reply)
    assert reply.error.code == 8, "%s: code %d, not ERROR_INVALID_ARGUMENT: %s" % (what, reply.error.code, reply.error)
    assert field in reply.error.message, "%s: the message does not name %s: %s" % (what, field, reply.error.message)
    return reply.error.message


def session_start(pb2, subject="", session_id="", obj="mug"):
    m = pb2.ClientMessage()
    s = m.session_start
    s.subject = subject
    s.object = obj
    s.session_id = session_id
    s.object_center.x, s.object_center.y, s.object_center.z = 0.12, -0.40, 1.15
    s.object_size.x, s.object_size.y, s.object_size.z = 0.06, 0.06, 0.12
    return m


def case_subject_dev_zero(rig):
    c = rig.unix()
    c.hello()
    for dev in ("/dev/zero", "/dev/urandom"):
        t0 = time.monotonic()
        r = c.request(session_start(rig.pb2, subject=dev), 2.0)
        expect_invalid(r, "session_start.subject", dev)
        assert time.monotonic() - t0 < 1.0, "%s: answered after %.2f s" % (dev, time.monotonic() - t0)
    c.close()


def case_fifo(rig):
    fifo = os.path.join(rig.work, "tree.fifo")
    os.mkfifo(fifo)
    c = rig.unix()
    c.hello()
    m = rig.pb2.ClientMessage()
    m.load_tree.path = fifo
    t0 = time.monotonic()
    rid = c.send(m)
    other = rig.unix()  # a new client meanwhile: its Hello must come
    other.hello()
    other.close()
    r = c.read(2.0)
    assert not isinstance(r, str) and r.reply.request_id == rid, "LoadTree(FIFO): no answer: %r" % (r,)
    expect_invalid(r.reply, "load_tree.path", "LoadTree(FIFO)")
    r = c.request(session_start(rig.pb2, subject=fifo), 2.0)
    expect_invalid(r, "session_start.subject", "SessionStart.subject(FIFO)")
    assert time.monotonic() - t0 < 1.5, "the FIFO requests took %.2f s" % (time.monotonic() - t0)
    c.close()


def case_huge_name(rig):
    c = rig.unix()
    c.hello()
    m = rig.pb2.ClientMessage()
    m.set_object.name = "n" * 1000000
    m.set_object.size.x = m.set_object.size.y = m.set_object.size.z = 0.1
    r = c.request(m)
    msg = expect_invalid(r, "set_object.name", "SetObject(1 MB name)")
    assert "128-byte cap" in msg, msg
    rig.status(c, 1.0)
    t = rig.tcp()
    t.hello()
    st = rig.status(t, 1.0)
    assert st.object_name == "box-60mm", "the object changed: %r" % st.object_name[:80]
    c.close()
    t.close()


def case_nul_path(rig):
    c = rig.unix()
    c.hello()
    m = rig.pb2.ClientMessage()
    m.load_tree.path = rig.tree + "\0/../../etc/shadow"
    msg = expect_invalid(c.request(m), "load_tree.path", "LoadTree(NUL)")
    assert "NUL" in msg, msg
    assert rig.status(c).tree_version == rig.tree_version, "the loaded tree changed"
    c.close()


def pipelined(rig, transport, away_s, expect_all):
    requests = 50000
    c = rig.unix(65536) if transport == "unix" else rig.tcp(65536)
    c.hello()
    m = rig.pb2.ClientMessage()
    m.get_status.SetInParent()
    frames = bytearray()
    for i in range(1, requests + 1):
        m.request_id = i
        frames += c.frame(m)
    sent = {"bytes": 0}

    def sender():
        view = memoryview(bytes(frames))
        c.sock.settimeout(away_s + GRACE_MS / 1000 + 20)
        try:
            while sent["bytes"] < len(view):
                sent["bytes"] += c.sock.send(view[sent["bytes"]:])
        except OSError:
            pass

    th = threading.Thread(target=sender, daemon=True)
    th.start()
    time.sleep(away_s)  # the client's absence is what is tested: it reads nothing for this long
    replies = 0
    while True:
        r = c.read(5.0)
        if isinstance(r, str):
            break
        kind = r.WhichOneof("body")
        if kind == "reply":
            replies += 1
            assert r.reply.request_id == replies, "%s: reply %d out of order" % (transport, r.reply.request_id)
            if replies == requests:
                break
            continue
        assert kind == "error", "%s: %s" % (transport, kind)
        if expect_all:
            raise AssertionError("%s: Error after %d replies: %s" % (transport, replies, r.error))
        assert r.error.code == 7, "%s: Error %s, not SLOW_CONSUMER" % (transport, r.error)
        end = c.read(5.0)
        assert end == "eof", "%s: after the SLOW_CONSUMER Error: %r" % (transport, end)
        c.close()
        th.join(5)
        return "%s away %.1f s: %d replies, then SLOW_CONSUMER, then the close" % (transport, away_s, replies)
    if expect_all:
        assert replies == requests, "%s: %d of %d replies (then %r)" % (transport, replies, requests, r)
        c.close()
        th.join(5)
        return "%s away %.1f s: all %d replies, in order" % (transport, away_s, replies)
    raise AssertionError("%s away %.1f s: %d replies and no SLOW_CONSUMER (then %r)" % (transport, away_s, replies, r))


def case_pipelined_unix(rig):
    return pipelined(rig, "unix", FRAME_TIMEOUT_MS * 3 / 1000, True)


def case_pipelined_tcp(rig):
    return pipelined(rig, "tcp", FRAME_TIMEOUT_MS * 3 / 1000, True)


def case_unread_unix(rig):
    return pipelined(rig, "unix", GRACE_MS / 1000 + 1.5, False)


def case_unread_tcp(rig):
    return pipelined(rig, "tcp", GRACE_MS / 1000 + 1.5, False)


def case_empty_name(rig):
    c = rig.unix()
    c.hello()
    m = rig.pb2.ClientMessage()
    m.set_object.name = ""
    m.set_object.size.x = m.set_object.size.y = m.set_object.size.z = 0.1
    m.set_object.center.x = 0.1
    expect_invalid(c.request(m), "set_object.name", "SetObject(no name)")
    c.close()


def case_newline_id(rig):
    c = rig.unix()
    c.hello()
    forged = "bad\n12:00:00.000 info: session forged started"
    expect_invalid(c.request(session_start(rig.pb2, session_id=forged)), "session_start.session_id", "newline id")
    expect_invalid(c.request(session_start(rig.pb2, obj="mug\nx")), "session_start.object", "newline object")
    m = rig.pb2.ClientMessage()
    m.session_resume.session_id = "bad\nname"
    expect_invalid(c.request(m), "session_resume.session_id", "newline resume id")
    made = os.listdir(rig.clips) if os.path.isdir(rig.clips) else []
    assert not any("\n" in d for d in made), "a directory with a newline: %r" % made
    assert "session forged" not in open(rig.log).read(), "the log has the forged line"
    c.close()


def case_hello_token(rig):
    t = rig.tcp()
    h = t.hello()
    assert not h.control_allowed and not h.token_required, "Hello over TCP with no token: %s" % h
    t.close()


def case_slow_subscriber(rig):
    c = rig.unix(4096)
    c.hello()
    m = rig.pb2.ClientMessage()
    m.subscribe.streams.append(rig.pb2.STREAM_PREDICTIONS)
    m.subscribe.policy = rig.pb2.DISCONNECT_WHEN_SLOW
    m.subscribe.queue_size = 2
    c.send(m)
    time.sleep(2.6)  # away past the close linger (2 s), within the grace: the absence is what is tested
    events = 0
    while True:
        r = c.read(5.0)
        assert not isinstance(r, str), "DISCONNECT_WHEN_SLOW: %s after %d events, no Error" % (r, events)
        kind = r.WhichOneof("body")
        if kind == "error":
            assert r.error.code == 7, "not SLOW_CONSUMER: %s" % r.error
            break
        events += kind == "prediction"
    assert c.read(5.0) == "eof", "no close after the SLOW_CONSUMER Error"
    c.close()
    return "read %d predictions, then SLOW_CONSUMER, then the close" % events


def case_tree_errors(rig):
    missing = os.path.join(rig.work, "missing.gmt")
    link = os.path.join(rig.work, "link.gmt")
    os.symlink(rig.tree, link)
    fifo = os.path.join(rig.work, "errors.fifo")
    os.mkfifo(fifo)
    c = rig.unix()
    c.hello()
    answers = {}
    for path in (missing, rig.work, fifo, link, "/root/.no-such-dir/tree.gmt"):
        m = rig.pb2.ClientMessage()
        m.load_tree.path = path
        msg = expect_invalid(c.request(m), "load_tree.path", "LoadTree(%s)" % path)
        answers[path] = msg.replace(path, "PATH")
    assert len(set(answers.values())) == 1, "the answers tell the cases apart: %r" % answers
    c.close()


QUICK = [case_subject_dev_zero, case_fifo, case_huge_name, case_nul_path, case_empty_name, case_newline_id,
         case_hello_token, case_tree_errors]
LONG = [case_pipelined_unix, case_pipelined_tcp, case_unread_unix, case_unread_tcp, case_slow_subscriber]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--graspd")
    p.add_argument("--graspctl")
    p.add_argument("--pb2-dir", required=True)
    p.add_argument("--source")
    p.add_argument("--only", help="comma-separated case names (without case_)")
    p.add_argument("--subscriber", metavar="SOCKET", help=argparse.SUPPRESS)  # the healthy subscriber's process
    args = p.parse_args()
    sys.path.insert(0, args.pb2_dir)
    from graspd.v1 import graspd_pb2 as pb2
    if args.subscriber:
        return subscriber_main(pb2, args.subscriber)
    if not (args.graspd and args.graspctl and args.source):
        p.error("--graspd, --graspctl and --source are required")

    rig = Rig(args, pb2)
    failures = []
    try:
        rig.start()
        sub = Subscriber(rig)  # returns once predictions flow
        rss0 = rss_kib(rig.graspd.pid)
        sub.measure()
        t0 = time.monotonic()
        wanted = set(args.only.split(",")) if args.only else None
        results = {}

        def run(case):
            name = case.__name__[5:]
            try:
                results[name] = case(rig) or "held"
            except Exception as e:  # noqa: BLE001  (every failure is reported, with its case)
                results[name] = None
                failures.append("%s: %s\n%s" % (name, e, traceback.format_exc(limit=3)))

        threads = [threading.Thread(target=run, args=(c,)) for c in LONG if not wanted or c.__name__[5:] in wanted]
        for t in threads:
            t.start()
        for case in QUICK:
            if not wanted or case.__name__[5:] in wanted:
                run(case)
        for t in threads:
            t.join(60)
        elapsed = time.monotonic() - t0
        rss1 = rss_kib(rig.graspd.pid)
        sub.finish()
        if rig.graspd.poll() is not None:
            failures.append("graspd exited (%s)" % rig.graspd.returncode)
        for name, what in results.items():
            print("hostile: %-16s %s" % (name, what if what else "FAILED"))
        print("hostile: healthy subscriber: %d predictions over %.1f s, longest gap %.1f ms (before prediction %d), "
              "%d dropped" % (sub.count, elapsed, sub.longest * 1000, sub.longest_at, sub.dropped))
        print("hostile: graspd VmRSS %d KiB before the cases, %d KiB after (%+d KiB); VmHWM %d KiB" %
              (rss0, rss1, rss1 - rss0, rss_kib(rig.graspd.pid, "VmHWM")))
        if sub.failure:
            failures.append(sub.failure)
        if sub.longest > MAX_GAP_S:
            failures.append("the healthy subscriber saw a gap of %.1f ms (at most %.0f)" % (sub.longest * 1000,
                                                                                           MAX_GAP_S * 1000))
        if rss1 - rss0 > MAX_RSS_GROWTH_KIB:
            failures.append("graspd's VmRSS grew by %d KiB (at most %d)" % (rss1 - rss0, MAX_RSS_GROWTH_KIB))
    except Exception as e:  # noqa: BLE001
        failures.append("the rig: %s\n%s" % (e, traceback.format_exc()))
    finally:
        rig.stop()
    if failures:
        for f in failures:
            print("hostile: FAILED %s" % f, file=sys.stderr)
        try:
            print("hostile: graspd's log:\n" + open(rig.log).read()[-4000:], file=sys.stderr)
        except (OSError, AttributeError):
            pass
        rig.cleanup()
        return 1
    rig.cleanup()
    print("hostile: every case held")
    return 0


if __name__ == "__main__":
    sys.exit(main())
