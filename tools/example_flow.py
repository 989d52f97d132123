#!/usr/bin/env python3
"""An external flow model in Python, written from docs/protocol.md: steady
uniform flow at the normal depth of the scene's inflow in a prismatic
channel (Manning), coupled to icejam-dem over LCM without LCM's Python
module: the UDP multicast transport is the few lines of class Bus, the
message types are those lcm-gen -p generates from messages/*.lcm.

    launch/run.sh S.yaml --flow-cmd "/usr/bin/python3 tools/example_flow.py --types DIR"

DIR holds the generated package icejam/ (the build makes it:
BUILD/python). Reads IJ_SCENE, IJ_RUN_ID, IJ_LCM_URL and IJ_KEY_FILE (the
run's key: every message is sealed and checked, class Seal). The
water does not feel the ice (one-way coupling): the stage is the normal
depth's whatever the ice does; the impulse the ice took from the water is
still booked in ice_impulse. --record F writes every flow state it sent as
JSON lines (the suite compares them with the exported results).
Exit 0 after a complete run, 1 with a message on any failure."""
import argparse
import hashlib
import hmac
import json
import math
import os
import select
import socket
import struct
import sys
import time
import urllib.parse

import yaml

MAGIC_SHORT, MAGIC_LONG = 0x4C433032, 0x4C433033
CHANNELS = ["ICEJAM_HELLO", "ICEJAM_FLOW", "ICEJAM_ICE", "ICEJAM_DIAG", "ICEJAM_FLOES",
            "ICEJAM_STATUS", "ICEJAM_REQUEST", "ICEJAM_END"]
TYPES = ["hello_t", "flow_state_t", "ice_state_t", "diag_t", "floes_t", "status_t",
         "request_t", "end_t"]


def fail(msg):
    sys.stderr.write("example_flow: error: %s\n" % msg)
    sys.exit(1)


class Seal:
    """The authentication trailer of docs/protocol.md: 64 bytes after each
    message, "IJA1", service name (8, NUL padded), pid (>I), sender id (>Q),
    sequence (>Q), HMAC-SHA-512-256 over channel NUL message trailer[0:32]."""
    SIZE = 64

    def __init__(self, path, service):
        try:
            st = os.stat(path)
            text = open(path).read()
        except OSError as e:
            fail("key file '%s': %s" % (path, e.strerror))
        if st.st_mode & 0o077:
            fail("key file '%s' may be read by others (mode %o): it must be 0600" % (path, st.st_mode & 0o777))
        if len(text) != 65 or not text.endswith("\n"):
            fail("key file '%s' is not 64 hexadecimal digits and a newline" % path)
        try:
            self.key = bytes.fromhex(text[:64])
        except ValueError:
            fail("key file '%s' is not 64 hexadecimal digits and a newline" % path)
        self.head = b"IJA1" + service.encode().ljust(8, b"\0") + struct.pack(">I", os.getpid() & 0xFFFFFFFF)
        self.sender = struct.unpack(">Q", os.urandom(8))[0]
        self.seq = 0
        self.seen = {}      # sender id -> sequence numbers seen (replays are dropped)

    def run_id(self):
        """The run id without IJ_RUN_ID: BLAKE2b-64 keyed with the key of 'icejam run id'."""
        h = hashlib.blake2b(b"icejam run id", digest_size=8, key=self.key).digest()
        return (struct.unpack(">Q", h)[0] & 0x7FFFFFFFFFFFFFFF) or 1

    def mac(self, channel, msg, head):
        return hmac.new(self.key, channel.encode() + b"\0" + msg + head, hashlib.sha512).digest()[:32]

    def seal(self, channel, msg):
        self.seq += 1
        head = self.head + struct.pack(">QQ", self.sender, self.seq)
        return msg + head + self.mac(channel, msg, head)

    def open(self, channel, data):
        """The message without its trailer, or None: no trailer, a MAC that
        does not verify (another run, or forged), our own, or a replay."""
        if len(data) < self.SIZE:
            return None
        msg, head, mac = data[:-64], data[-64:-32], data[-32:]
        if head[:4] != b"IJA1" or not hmac.compare_digest(mac, self.mac(channel, msg, head)):
            return None
        sender, seq = struct.unpack(">QQ", head[16:32])
        if sender == self.sender:
            return None
        seen = self.seen.setdefault(sender, set())
        if seq in seen:
            return None
        seen.add(seq)
        return msg


class Bus:
    """LCM's UDP multicast wire format (udpm://group:port?ttl=N): datagrams
    "LC02" seqno channel NUL payload, or fragments "LC03" seqno size offset
    fragment_no n_fragments (the first with the channel)."""
    FRAG = 1400

    def __init__(self, url, seal):
        self.seal = seal
        u = urllib.parse.urlparse(url)
        if u.scheme != "udpm":
            fail("IJ_LCM_URL '%s' is not udpm://group:port" % url)
        q = urllib.parse.parse_qs(u.query)
        self.addr = (u.hostname, u.port or 7667)
        self.rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
        self.rx.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.rx.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF,
                           int(q.get("recv_buf_size", ["4194304"])[0]))
        self.rx.bind(("", self.addr[1]))
        mreq = struct.pack("4s4s", socket.inet_aton(self.addr[0]), socket.inet_aton("0.0.0.0"))
        self.rx.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, mreq)
        self.tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
        self.tx.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, int(q.get("ttl", ["0"])[0]))
        self.tx.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
        self.seq = 0
        self.parts = {}

    def publish(self, channel, data):
        data = self.seal.seal(channel, data)
        ch = channel.encode() + b"\0"
        self.seq = (self.seq + 1) & 0xFFFFFFFF
        if 8 + len(ch) + len(data) <= self.FRAG:
            self.tx.sendto(struct.pack(">II", MAGIC_SHORT, self.seq) + ch + data, self.addr)
            return
        first = self.FRAG - 20 - len(ch)
        chunks = [data[:first]] + [data[i:i + self.FRAG - 20]
                                   for i in range(first, len(data), self.FRAG - 20)]
        off = 0
        for k, c in enumerate(chunks):
            hdr = struct.pack(">IIIIHH", MAGIC_LONG, self.seq, len(data), off, k, len(chunks))
            self.tx.sendto(hdr + (ch if k == 0 else b"") + c, self.addr)
            off += len(c)

    def receive(self, timeout):
        """(channel, payload) of the next whole message, or None after timeout s."""
        end = time.monotonic() + timeout
        while True:
            left = end - time.monotonic()
            if left <= 0 or not select.select([self.rx], [], [], left)[0]:
                return None
            d, sender = self.rx.recvfrom(65536)
            magic, seq = struct.unpack(">II", d[:8])
            if magic == MAGIC_SHORT:
                ch, _, payload = d[8:].partition(b"\0")
                payload = self.seal.open(ch.decode(), payload)
                if payload is not None:
                    return ch.decode(), payload
                continue
            if magic != MAGIC_LONG:
                continue
            size, off, k, n = struct.unpack(">IIHH", d[8:20])
            body = d[20:]
            key = (sender, seq)
            p = self.parts.setdefault(key, {"ch": None, "buf": bytearray(size), "got": set()})
            if k == 0:
                ch, _, body = body.partition(b"\0")
                p["ch"] = ch.decode()
            p["buf"][off:off + len(body)] = body
            p["got"].add(k)
            if len(p["got"]) == n and p["ch"] is not None:
                del self.parts[key]
                payload = self.seal.open(p["ch"], bytes(p["buf"]))
                if payload is not None:
                    return p["ch"], payload


def fnv1a(h, data):
    for b in data:
        h = ((h ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


def signed64(u):
    return u - (1 << 64) if u >= (1 << 63) else u


class Scene:
    """What the hello and the model need of the scene (docs/scene.md)."""

    def __init__(self, path):
        raw = open(path, "rb").read()
        self.path, self.text = path, raw.decode()
        y = yaml.safe_load(self.text)
        self.name = y.get("name", "scene")
        t = y["time"]
        self.dt = float(t["dt_couple"])
        self.duration = float(t["duration"])
        self.nsteps = int(math.floor(self.duration / self.dt + 0.5))
        self.output_interval = float(t.get("output_interval", self.dt))
        self.snapshot_interval = float(t.get("snapshot_interval", 0.0))
        cp = y.get("coupling", {}) or {}
        scheme = cp.get("scheme", "gauss-seidel")
        if scheme not in ("gauss-seidel", "jacobi"):
            fail(f"coupling.scheme {scheme!r}: this example speaks gauss-seidel and jacobi; "
                 "implicit windows need a model that can redo a window (docs/protocol.md, "
                 "\"Implicit windows\")")
        self.scheme = {"gauss-seidel": 0, "jacobi": 1}[scheme]
        self.resend = float(cp.get("resend_timeout", 0.5))
        self.silent = float(cp.get("silent_limit", 20.0))
        c = y["channel"]
        # the scene hash: its bytes, then those of the files it names, in this order
        h = fnv1a(14695981039346656037, raw)
        folder = os.path.dirname(path)
        named = [c.get("survey")] + [((y.get("ice") or {}).get("pack") or {}).get("file")]
        for f in named:
            if f:
                h = fnv1a(h, open(os.path.join(folder, f), "rb").read())
        self.hash = signed64(h)
        if c["shape"] not in ("rectangular", "trapezoidal"):
            fail("%s: channel.shape '%s': this example computes prismatic channels only"
                 % (path, c["shape"]))
        L, b, hb = float(c["length"]), float(c["bottom_width"]), float(c["bank_height"])
        self.m = float(c.get("side_slope", 0.0)) if c["shape"] == "trapezoidal" else 0.0
        self.S, self.n_manning, self.b = float(c["slope"]), float(c["manning_n"]), b
        n = int(round(L / float(c.get("spacing", 3.0)))) + 1   # sections (docs/protocol.md)
        dx = L / (n - 1)
        self.x = [L if i == n - 1 else i * dx for i in range(n)]
        self.z_bed = [float(c.get("z_downstream", 0.0)) + self.S * (L - x) for x in self.x]
        half = 0.5 * b + self.m * hb
        self.width, self.y_left, self.y_right = [2 * half] * n, [half] * n, [-half] * n
        self.gauges = y.get("gauges", []) or []
        fl = y["flow"]
        # the seepage coefficient c = rho_w / (k_p d_s), d_s = 6 V / S of
        # flow.floe (docs/protocol.md, flow_state_t.porous_force)
        fd = (fl.get("floe") or {})
        r2 = 0.5 * float(fd.get("thickness", 0.6))
        r1 = 0.5 * float(fd.get("diameter", 2.6)) - r2
        pi = math.pi
        V = 2 * pi * r1 * r1 * r2 + pi * pi * r1 * r2 * r2 + 4.0 / 3.0 * pi * r2 ** 3
        S = 2 * pi * r1 * r1 + 2 * pi * pi * r1 * r2 + 4 * pi * r2 * r2
        self.c_porous = float(fl.get("water_density", 1000.0)) / (float(fl.get("k_p", 0.7)) * 6 * V / S)
        up = fl["upstream"]
        self.Q = float(up["discharge"]) if "discharge" in up else float(up["hydrograph"][0][1])
        if self.S <= 0:
            fail("%s: channel.slope %g: a normal depth needs a positive slope" % (path, self.S))


def normal_depth(s):
    """Manning: Q = A R^(2/3) S^(1/2) / n in the trapezoid, by bisection."""
    def q(h):
        A = (s.b + s.m * h) * h
        P = s.b + 2 * h * math.sqrt(1 + s.m * s.m)
        return A * (A / P) ** (2.0 / 3.0) * math.sqrt(s.S) / s.n_manning
    lo, hi = 0.0, 1.0
    while q(hi) < s.Q:
        hi *= 2
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if q(mid) < s.Q else (lo, mid)
    return 0.5 * (lo + hi)


class Partner:
    def __init__(self, types, scene, bus, run_id, record):
        self.T, self.s, self.bus, self.run_id = types, scene, bus, run_id
        self.record = open(record, "w") if record else None
        self.sent = {}                 # our flow states by step (re-sent on request)
        self.ice = {}                  # the DEM's ice states by step
        self.dem_hello = None
        self.dem_ready = False
        self.dem_end = None
        self.last_heard = time.monotonic()
        self.t_open = time.monotonic()
        self.last_status = 0.0
        self.progress = (-1, 0.0)
        self.published = {ch: 0 for ch in CHANNELS}
        self.diag_seen, self.floes_seen = set(), set()
        self.snap_every = (int(math.floor(scene.snapshot_interval / scene.dt + 0.5))
                           if scene.snapshot_interval > 0 else 0)

    def msg(self, name):
        m = getattr(self.T, name)()
        m.run_id = self.run_id
        return m

    def fingerprints(self):
        return [signed64(getattr(self.T, t)._get_hash_recursive([])) for t in TYPES]

    def hello(self):
        s, h = self.s, self.msg("hello_t")
        h.step, h.time, h.service, h.partner = -1, 0.0, "flow", "dem"
        h.ready = 1 if self.dem_hello else 0
        h.scene_hash, h.scene_name = s.hash, s.name
        h.scene_path, h.scene_text = os.path.basename(s.path), ""   # the text is not broadcast
        h.scheme, h.dt_couple, h.nsteps, h.restart_step = s.scheme, s.dt, s.nsteps, 0
        h.output_interval, h.snapshot_interval = s.output_interval, s.snapshot_interval
        h.ntypes, h.type_name, h.fingerprint = 8, ["icejam." + t for t in TYPES], self.fingerprints()
        h.nsections, h.chainage, h.z_bed = len(s.x), s.x, s.z_bed
        h.width, h.y_left, h.y_right = s.width, s.y_left, s.y_right
        h.ngauges = len(s.gauges)
        h.gauge_name = [g["name"] for g in s.gauges]
        h.gauge_chainage = [float(g["chainage"]) for g in s.gauges]
        self.publish("ICEJAM_HELLO", h, count=self.published["ICEJAM_HELLO"] == 0)

    def publish(self, channel, m, count=True):
        self.bus.publish(channel, m.encode())
        if count:
            self.published[channel] += 1

    def status(self, state, text=""):
        st = self.msg("status_t")
        st.step, st.time = self.progress
        st.service, st.state, st.text = "flow", state, text
        st.wall_seconds = time.monotonic() - self.t_open
        st.nsteps, st.duration = self.s.nsteps, self.s.nsteps * self.s.dt
        self.publish("ICEJAM_STATUS", st, count=False)   # heartbeats are not counted
        self.last_status = time.monotonic()

    def handle(self, channel, data):
        """React to one message of the bus: store, answer, or ignore it."""
        if channel not in ("ICEJAM_HELLO", "ICEJAM_ICE", "ICEJAM_STATUS", "ICEJAM_REQUEST",
                           "ICEJAM_END", "ICEJAM_DIAG", "ICEJAM_FLOES"):
            return
        try:
            m = getattr(self.T, TYPES[CHANNELS.index(channel)]).decode(data)
        except Exception:
            return   # another type's fingerprint or a damaged message: not ours
        if m.run_id != self.run_id or getattr(m, "service", "dem") != "dem":
            return   # another run, or our own publication coming back
        self.last_heard = time.monotonic()
        if channel == "ICEJAM_HELLO":
            first = self.dem_hello is None
            self.dem_hello = m
            self.dem_ready = self.dem_ready or m.ready == 1
            if m.scene_hash != self.s.hash:
                fail("the DEM's scene hash %d differs from ours %d" % (m.scene_hash, self.s.hash))
            if first or not m.ready:
                self.hello()
        elif channel == "ICEJAM_ICE":
            self.ice.setdefault(m.step, m)
        elif channel == "ICEJAM_DIAG":
            self.diag_seen.add(m.step)
        elif channel == "ICEJAM_FLOES":
            self.floes_seen.add(m.step)
        elif channel == "ICEJAM_REQUEST":
            if m.channel == "ICEJAM_FLOW" and m.step in self.sent:
                self.bus.publish("ICEJAM_FLOW", self.sent[m.step])
            elif m.channel == "ICEJAM_HELLO":
                self.hello()
        elif channel == "ICEJAM_STATUS" and m.state == 2:
            fail("the DEM failed at t = %g s: %s" % (m.time, m.text))
        elif channel == "ICEJAM_END":
            if not m.ok:
                fail("the DEM ended failed: %s" % m.text)
            if self.dem_end is None and self.published["ICEJAM_END"]:
                self.bus.publish("ICEJAM_END", self.end_bytes)   # answer once
            self.dem_end = m

    def wait(self, ready, what, step, on_timeout, silent_ok=False):
        """Serve the bus until ready(); every resend_timeout call on_timeout().
        Returns False if the DEM fell silent and silent_ok, else fails."""
        retry = time.monotonic() + self.s.resend
        while not ready():
            now = time.monotonic()
            if now - self.last_heard > self.s.silent:
                text = ("partner 'dem' silent for %.1f s (limit coupling.silent_limit = %g s) "
                        "while waiting for %s of step %d" % (now - self.last_heard, self.s.silent,
                                                             what, step))
                if silent_ok:
                    sys.stderr.write("example_flow: warning: %s\n" % text)
                    return False
                fail(text)
            if now >= retry:
                on_timeout()
                retry = now + self.s.resend
            if now - self.last_status >= 0.5:
                self.status(0)
            got = self.bus.receive(min(0.05, max(0.001, retry - now)))
            if got:
                self.handle(*got)
        return True

    def request(self, step, channel="ICEJAM_ICE"):
        q = self.msg("request_t")
        q.step, q.time, q.service, q.channel = step, self.progress[1], "flow", channel
        self.publish("ICEJAM_REQUEST", q)

    def wait_extra(self, k):
        """The DEM's diagnostics of window k and its floe snapshot after it
        (at -1 and after every window k with (k + 1) % snap_every == 0), asked
        for when lost, so that the log holds every row (docs/protocol.md)."""
        if k < 0 and self.snap_every == 0:
            return
        if k >= 0:
            self.wait(lambda: k in self.diag_seen, "the diagnostics", k,
                      lambda: self.request(k, "ICEJAM_DIAG"))
        if self.snap_every and (k == -1 or (k + 1) % self.snap_every == 0):
            self.wait(lambda: k in self.floes_seen, "the floe snapshot", k,
                      lambda: self.request(k, "ICEJAM_FLOES"))

    def end_timeout(self):
        """Waiting for the DEM's end: ours again, and ask for the DEM's."""
        self.bus.publish("ICEJAM_END", self.end_bytes)
        self.request(self.s.nsteps - 1, "ICEJAM_END")

    def send_flow(self, step, t, depth, ice_used):
        s, f = self.s, self.msg("flow_state_t")
        n = len(s.x)
        A = (s.b + s.m * depth) * depth
        f.step, f.time, f.n = step, t, n
        f.stage = [z + depth for z in s.z_bed]
        f.discharge, f.velocity = [s.Q] * n, [s.Q / A] * n
        U = s.Q / A
        # the water in the pores moves with the flow (v_p = U): c v_p |v_p|;
        # no under-ice shear (the water ignores the ice)
        f.porous_force, f.shear_force = [s.c_porous * U * abs(U)] * n, [0.0] * n
        f.slope = [-s.S] * n                                      # dH/dx of uniform flow
        f.water_volume = A * s.x[-1]
        f.inflow_volume = f.outflow_volume = s.Q * t
        f.momentum = 1000.0 * s.Q * s.x[-1]                      # rho Q L, kg m/s
        f.ice_impulse = -sum(ice_used.drag) * s.dt if (step > 0 and ice_used) else 0.0
        f.window, f.window_error = 1, float("nan")               # fixed windows of dt_couple
        data = f.encode()
        self.sent[step] = data
        self.sent.pop(step - 8, None)                             # keep the last 8
        self.bus.publish("ICEJAM_FLOW", data)
        self.published["ICEJAM_FLOW"] += 1
        if self.record:
            self.record.write(json.dumps({"step": step, "time": t, "stage": f.stage}) + "\n")

    def run(self):
        s = self.s
        self.hello()
        # done when we hold the DEM's hello with ready = 1; ours went out with
        # ready = 1 as soon as we held the DEM's (handle)
        self.wait(lambda: self.dem_hello is not None and self.dem_ready, "the hello", -1, self.hello)
        depth = normal_depth(s)
        self.send_flow(-1, 0.0, depth, None)                      # open water: the pack floats on it
        self.wait(lambda: -1 in self.ice, "the ice state", -1, lambda: self.request(-1))
        self.wait_extra(-1)
        self.send_flow(0, 0.0, depth, None)                       # the same: the water ignores the ice
        for k in range(s.nsteps):
            need = k - 1 if s.scheme == 1 else k
            self.wait(lambda: need in self.ice, "the ice state", need, lambda: self.request(need))
            self.wait_extra(need)
            self.send_flow(k + 1, (k + 1) * s.dt, depth, self.ice[need])
            self.ice.pop(need - 1, None)
            self.progress = (k, (k + 1) * s.dt)
            if time.monotonic() - self.last_status >= 0.5:
                self.status(0)
        if s.scheme == 1:
            self.wait_extra(s.nsteps - 1)      # jacobi: the last window's came after its ice state
        self.bus.publish("ICEJAM_FLOW", self.sent[s.nsteps])     # once more, for the logger
        e = self.msg("end_t")
        e.step, e.time, e.service, e.ok, e.text = s.nsteps, s.nsteps * s.dt, "flow", 1, ""
        self.published["ICEJAM_END"] = 1
        e.nchannels, e.channel = len(CHANNELS), CHANNELS
        e.count = [self.published[ch] for ch in CHANNELS]
        e.resends = e.duplicates = e.foreign = e.rejected = 0
        e.wall_seconds = time.monotonic() - self.t_open
        e.wait_seconds = e.couple_seconds = 0.0
        self.end_bytes = e.encode()
        self.bus.publish("ICEJAM_END", self.end_bytes)
        self.status(1, "finished")
        # every state was exchanged: a DEM end that never comes is a warning
        # (the export reports it), as in common/couple.c
        self.wait(lambda: self.dem_end is not None, "the end message", s.nsteps,
                  self.end_timeout, silent_ok=True)
        if self.record:
            self.record.close()
        print("example_flow: %d windows, normal depth %.6f m, Q %g m^3/s" % (s.nsteps, depth, s.Q))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--types", required=True, help="folder holding the lcm-gen -p package icejam/")
    ap.add_argument("--record", help="write every flow state sent here (JSON lines)")
    a = ap.parse_args()
    sys.path.insert(0, a.types)
    try:
        import icejam
    except ImportError as e:
        fail("no generated types in '%s' (%s): build them with lcm-gen -p messages/*.lcm" % (a.types, e))
    for v in ("IJ_SCENE", "IJ_LCM_URL", "IJ_KEY_FILE"):
        if not os.environ.get(v):
            fail("%s is not set (launch/run.sh sets it)" % v)
    scene = Scene(os.environ["IJ_SCENE"])
    seal = Seal(os.environ["IJ_KEY_FILE"], "flow")
    rid = os.environ.get("IJ_RUN_ID")
    run_id = int(rid) if rid else seal.run_id()
    Partner(icejam, scene, Bus(os.environ["IJ_LCM_URL"], seal), run_id, a.record).run()


if __name__ == "__main__":
    main()
