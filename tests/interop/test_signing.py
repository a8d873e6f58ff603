"""MAVLink 2 signing (issue 12) with real clients: pymavlink's `setup_signing` and MAVProxy's
`signing setup PASSPHRASE`, against ArduPilot's policy as the vehicle implements it.

Every signature is also checked here by hand (SHA-256 over key + frame + link id + 48-bit
timestamp, first 6 bytes), and timestamps are compared with the wall clock in ArduPilot's unit
(10 us since 2015-01-01). Drops are seen as what does not come back (no COMMAND_ACK, no arm)
and, for the first drop of a run, in the vehicle's report
"Signing: dropped N unsigned, M bad, K replayed, J stale" (at most one a wall-clock minute).

All traffic is to 127.0.0.1; the one test that binds 0.0.0.0 (--allow-remote) sends nothing
out (--out none) and connects over loopback only.
"""

from __future__ import annotations

import hashlib
import os
import socket
import stat
import struct
import subprocess
import time
import tomllib
from pathlib import Path

import pytest
from pymavlink import mavutil
from pymavlink.dialects.v10 import ardupilotmega as mav1
from pymavlink.dialects.v20 import ardupilotmega as mav2

from conftest import REPO_ROOT, Sitl, default_speedup, free_port, sitl_binary
from test_mavproxy import start_mavproxy

PASSPHRASE = "firedrone-interop-crew"
KEY = hashlib.sha256(PASSPHRASE.encode()).digest()  # what MAVProxy makes of the passphrase
OTHER_KEY = hashlib.sha256(b"another crew").digest()
WRONG_KEY = hashlib.sha256(b"not the vehicle's key").digest()
ZERO_KEY = bytes(32)

EPOCH_2015 = 1420070400
ONE_MINUTE = 6_000_000  # in signing timestamp units (10 us)
ARMED = mav2.MAV_MODE_FLAG_SAFETY_ARMED
ARM = mav2.MAV_CMD_COMPONENT_ARM_DISARM
ACCEPTED = mav2.MAV_RESULT_ACCEPTED
GUIDED = 4
SIGNED_FLAG = 0x01  # MAVLINK_IFLAG_SIGNED
ARMED_REFUSAL = "ERROR: Won't setup signing when armed"

# Signing runs on the wall clock; the simulated one matters only in that a vehicle armed on the
# ground disarms itself after DISARM_DELAY (10 s simulated), and the armed checks here take a
# few wall seconds: real time.
pytestmark = pytest.mark.sitl_speedup(1)


def ts_now() -> int:
    """The signing clock: 10 us units since 2015-01-01 UTC."""
    return int((time.time() - EPOCH_2015) * 100_000)


def signature(buf: bytes) -> tuple[int, int, bytes] | None:
    """(link id, timestamp, 6-byte signature) of a signed MAVLink 2 frame, else None."""
    if len(buf) < 12 or buf[0] != 0xFD or not buf[2] & SIGNED_FLAG:
        return None
    assert len(buf) == 10 + buf[1] + 2 + 13, f"signed frame of {len(buf)} bytes, payload {buf[1]}"
    link_id = buf[-13]
    lo, hi = struct.unpack("<IH", buf[-12:-6])
    return link_id, lo | hi << 32, bytes(buf[-6:])


def verifies(buf: bytes, key: bytes) -> bool:
    """The signature recomputed by hand: SHA-256(key + everything before the 6 bytes)[:6]."""
    return hashlib.sha256(key + bytes(buf[:-6])).digest()[:6] == bytes(buf[-6:])


def packer(key: bytes | None, link_id: int = 0, timestamp: int | None = None, system: int = 255,
           component: int = 190):
    """A bare pymavlink MAVLink 2 encoder (no connection): frames are built here as bytes."""
    m = mav2.MAVLink(None, srcSystem=system, srcComponent=component)
    if key is not None:
        m.signing.secret_key = key
        m.signing.sign_outgoing = True
        m.signing.link_id = link_id
        m.signing.timestamp = ts_now() if timestamp is None else timestamp
    return m


def command_bytes(m, command: int, *params, target=(1, 1)) -> bytes:
    p = list(params) + [0.0] * (7 - len(params))
    buf = m.command_long_encode(target[0], target[1], command, 0, *p).pack(m)
    m.seq = (m.seq + 1) % 256
    return buf


class RawUdp:
    """A UDP socket on 127.0.0.1 that sends given bytes to the vehicle's --listen udp port and
    decodes what comes back (no key: signed frames are parsed, not checked)."""

    def __init__(self, sitl):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.setblocking(False)
        self.to = ("127.0.0.1", sitl.udp_port)
        self.parser = mav2.MAVLink(None)
        self.parser.robust_parsing = True
        self.msgs: list = []

    def send(self, buf: bytes):
        self.sock.sendto(buf, self.to)

    def pump(self, seconds: float):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            try:
                data = self.sock.recv(65536)
            except BlockingIOError:
                time.sleep(0.01)
                continue
            self.msgs += [m for m in self.parser.parse_buffer(data) or [] if m.get_type() != "BAD_DATA"]

    def acks(self, command: int) -> list:
        return [m for m in self.msgs if m.get_type() == "COMMAND_ACK" and m.command == command]

    def close(self):
        self.sock.close()


# --------------------------------------------------------------------------- client helpers


def ready(c, timeout: float = 10.0):
    """Wait for the vehicle's HEARTBEAT (pymavlink switches to MAVLink 2 on it), then use the
    connection's current MAVLink object (the switch replaces it)."""
    hb = c.wait_heartbeat(timeout=timeout)
    assert c.conn.mavlink20(), "pymavlink did not switch to MAVLink 2 on the vehicle's HEARTBEAT"
    c.mav = c.conn.mav
    return hb


def use_key(c, key: bytes, **kw):
    """pymavlink's own signing on this connection: signs what it sends, checks what it gets.

    Frames pymavlink refuses (BAD_DATA "Invalid signature") are sorted: `c.reordered` holds
    those whose signature is right by hand but whose timestamp is below one already accepted
    on that link id (sent out of signing order: see UDP_REORDER); `c.bad` all others."""
    c.conn.setup_signing(key, sign_outgoing=True, **kw)
    c.mav = c.conn.mav
    c.reordered, c.bad, c.max_ts = [], [], {}
    plain_count = type(c)._count.__get__(c)

    def count(m):
        plain_count(m)
        buf = bytes(m.data) if m.get_type() == "BAD_DATA" else bytes(m.get_msgbuf())
        sig = signature(buf) if len(buf) > 25 and buf[0] == 0xFD else None
        if m.get_type() != "BAD_DATA":
            if sig is not None:
                c.max_ts[sig[0]] = max(c.max_ts.get(sig[0], 0), sig[1])
        elif sig is not None and verifies(buf, key) and sig[1] <= c.max_ts.get(sig[0], -1):
            c.reordered.append(buf)
        else:
            c.bad.append((m.reason, buf))

    c._count = count


def refused(c) -> tuple[int, int]:
    """(frames refused for a wrong or missing signature, frames refused only for their order)."""
    return len(c.bad), len(c.reordered)


def wait_text(c, text: str, timeout: float = 5.0, prefix: bool = False):
    """The next STATUSTEXT that is `text` (or starts with it, `prefix`), reassembled from
    MAVLink 2 chunks (texts over 50 characters go in parts sharing an id, chunk_seq 0, 1, ...).
    Returns the first part, with the whole text as `.full_text`."""
    deadline = time.monotonic() + timeout
    chunks: dict[int, dict[int, object]] = {}
    while True:
        m = c.recv("STATUSTEXT", max(0.05, deadline - time.monotonic()),
                   what=f"STATUSTEXT {text!r}{' ...' if prefix else ''}")
        if m.id == 0:
            head, full = m, m.text
        else:
            parts = chunks.setdefault(m.id, {})
            parts[m.chunk_seq] = m
            ends = [q for q, x in parts.items() if len(x.text) < 50]
            if not ends or set(range(min(ends) + 1)) - set(parts):
                continue
            head = parts[0]
            full = "".join(parts[q].text for q in range(min(ends) + 1))
        if full.startswith(text) if prefix else full == text:
            head.full_text = full
            return head


def key_vehicle(c, key: bytes = KEY):
    """SETUP_SIGNING from this (loopback, still unsigned) client, then pymavlink's
    setup_signing on it at once (nothing unsigned goes out after the key). Returns the signed
    "Signing on" STATUSTEXT."""
    c.mav.setup_signing_send(c.ts, c.tc, list(key), ts_now())
    use_key(c, key)
    st = wait_text(c, "Signing on")
    assert st._signed and verifies(st.get_msgbuf(), key), "'Signing on' itself is signed"
    # Whatever arrived before "Signing on" was sent before the key (unsigned): not counted.
    c.reordered.clear()
    c.bad.clear()
    return st


def heartbeat(c, timeout: float = 3.0, cond=None):
    return c.recv("HEARTBEAT", timeout,
                  cond=lambda m: m.get_srcComponent() == 1 and m.type != mav2.MAV_TYPE_GCS
                  and (cond is None or cond(m)),
                  what="vehicle HEARTBEAT" + ("" if cond is None else " matching the condition"))


def acks_within(c, command: int, seconds: float) -> list:
    """Every COMMAND_ACK for `command` in the next `seconds` (BAD_DATA counted in c.seen)."""
    out = []
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        m = c.recv("COMMAND_ACK", end - time.monotonic(), cond=lambda m: m.command == command,
                   fail=False)
        if m is not None:
            out.append(m)
    return out


def armed_now(c) -> bool:
    return bool(heartbeat(c).base_mode & ARMED)


def set_guided(c):
    c.command_long(mav2.MAV_CMD_DO_SET_MODE, mav2.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, GUIDED)
    ack = c.wait_ack(mav2.MAV_CMD_DO_SET_MODE)
    assert ack.result == ACCEPTED, ack.to_dict()
    heartbeat(c, cond=lambda h: h.custom_mode == GUIDED)


def arm(c, value: int = 1):
    c.command_long(ARM, value)
    ack = c.wait_ack(ARM)
    assert ack.result == ACCEPTED, f"{'arm' if value else 'disarm'}: {ack.to_dict()}"
    heartbeat(c, 5, cond=lambda h: bool(h.base_mode & ARMED) == bool(value))
    return ack


def check_signed_stream(c, key: bytes, seconds: float, min_frames: int = 3,
                        ahead_s: float = 5.0) -> dict:
    """Receives for `seconds`: every frame must be a MAVLink 2 frame signed with `key` (checked
    by pymavlink and by hand), on one link id, timestamps strictly rising, not behind the wall
    clock by more than 5 s nor ahead by more than `ahead_s` (a minute more after a restart)."""
    bad0, reordered0 = refused(c)
    n, hbs, ids, last_ts = 0, 0, set(), None
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        c.gcs_heartbeat()
        m = c.conn.recv_match(blocking=True, timeout=0.1)
        if m is None:
            continue
        c._count(m)
        if m.get_type() == "BAD_DATA":
            continue
        buf = bytes(m.get_msgbuf())
        sig = signature(buf)
        # pymavlink checks the signatures of messages its dialect knows (an UNKNOWN_n is
        # decoded before the check); the hand check covers every frame.
        assert sig is not None, f"unsigned {m.get_type()}: {buf.hex()}"
        assert m._signed or m.get_type().startswith("UNKNOWN_"), f"{m.get_type()} not _signed"
        assert verifies(buf, key), f"{m.get_type()} does not verify by hand: {buf.hex()}"
        link_id, ts, _ = sig
        ids.add(link_id)
        assert last_ts is None or ts > last_ts, f"timestamp {ts} after {last_ts}"
        now = ts_now()
        assert now - 500_000 < ts < now + ahead_s * 100_000, f"timestamp {ts}, clock {now}"
        last_ts = ts
        n += 1
        if m.get_type() == "HEARTBEAT" and m.get_srcComponent() == 1:
            hbs += 1
    assert len(c.bad) == bad0, f"frames refused by pymavlink (BAD_DATA): {c.bad[bad0:]}"
    assert n >= min_frames and hbs >= int(seconds) - 1, f"{n} frames, {hbs} HEARTBEATs in {seconds} s"
    assert len(ids) == 1, f"link ids {ids} on one link"
    return {"frames": n, "heartbeats": hbs, "link_id": ids.pop(), "last_ts": last_ts,
            "reordered": len(c.reordered) - reordered0}


# --------------------------------------------------------------------------- a. both directions


def test_pymavlink_setup_signing_both_directions(sitl_factory):
    sitl = sitl_factory(extra_out=0)
    c = sitl.tcp()
    hb = ready(c)
    assert signature(bytes(hb.get_msgbuf())) is None, "signed before any key"
    obs = sitl.udpin(source_system=253)  # on the --out link, never keyed locally
    ready(obs)

    st = key_vehicle(c)
    t_on = ts_now()
    sig = signature(bytes(st.get_msgbuf()))
    assert abs(sig[1] - t_on) < 500_000, f"'Signing on' timestamp {sig[1]}, clock {t_on}"

    # Signed requests are obeyed (pymavlink signs them: sign_outgoing=True).
    c.set_message_interval(mav2.MAVLINK_MSG_ID_ATTITUDE, 20)
    assert c.wait_ack(mav2.MAV_CMD_SET_MESSAGE_INTERVAL).result == ACCEPTED
    pv = c.read_param("WPNAV_SPEED")
    assert pv._signed and pv.param_value > 0
    c.command_long(mav2.MAV_CMD_REQUEST_MESSAGE, mav2.MAVLINK_MSG_ID_AUTOPILOT_VERSION)
    assert c.wait_ack(mav2.MAV_CMD_REQUEST_MESSAGE).result == ACCEPTED
    av = c.recv("AUTOPILOT_VERSION", 3)
    assert av._signed

    stream = check_signed_stream(c, KEY, 3.0, min_frames=50)
    s = c.conn.mav.signing
    print(f"TCP link: {stream}; pymavlink: {s.goodsig_count} good, {s.badsig_count} bad, "
          f"{s.reject_count} rejected")
    assert s.goodsig_count >= stream["frames"] and s.reject_count == 0
    assert s.badsig_count == len(c.reordered), "refused for anything but order (UDP_REORDER)"

    # The other link's frames are signed too, with that link's own id: from its own copy of
    # "Signing on" on, every frame verifies with the key.
    wait_text(obs, "Signing on")
    n_obs, obs_ids = 0, set()
    end = time.monotonic() + 2.0
    while time.monotonic() < end:
        m = obs.conn.recv_match(blocking=True, timeout=0.1)
        if m is None:
            continue
        buf = bytes(m.get_msgbuf())
        sig = signature(buf)
        assert sig is not None and verifies(buf, KEY), f"--out link: {m.get_type()} {buf.hex()}"
        obs_ids.add(sig[0])
        n_obs += 1
    print(f"--out link: {n_obs} frames, link ids {obs_ids}")
    assert n_obs >= 2 and len(obs_ids) == 1 and obs_ids != {stream["link_id"]}, (
        n_obs, obs_ids, stream["link_id"])


# Frames to one link leave in the order they were signed (link::flush appends only to a link's
# last datagram): a frame that overtook an older one would be refused as an old timestamp.
def test_frames_leave_in_signing_order(sitl):
    c = sitl.tcp()
    ready(c)
    obs = sitl.udpin(source_system=253)
    ready(obs)
    key_vehicle(c)
    wait_text(obs, "Signing on")
    use_key(obs, KEY)
    end = time.monotonic() + 5.0
    while time.monotonic() < end:
        for x in (c, obs):
            x.gcs_heartbeat()
            x.poll()
        time.sleep(0.01)
    out_of_order = {x.name: [(f[7], signature(f)[1]) for f in x.reordered] for x in (c, obs)}
    print(f"refused for their order (message id, timestamp): {out_of_order}")
    assert c.bad == [] and obs.bad == [], (c.bad, obs.bad)
    assert out_of_order == {"tcp": [], "udpin": []}


# --------------------------------------------------------------------------- b. who is obeyed


def test_only_signed_commands_are_obeyed(sitl_factory):
    sitl = sitl_factory(extra_out=1)
    c = sitl.tcp()
    ready(c)
    key_vehicle(c)
    set_guided(c)

    # The run's first dropped frame: one unsigned MAVLink 2 COMMAND_LONG arm over UDP.
    raw = RawUdp(sitl)
    raw.send(command_bytes(packer(None, system=200), ARM, 1))
    report = wait_text(c, "Signing: dropped", prefix=True)
    assert report.full_text == "Signing: dropped 1 unsigned, 0 bad, 0 replayed, 0 stale", (
        report.full_text)
    assert report.severity == mav2.MAV_SEVERITY_WARNING
    # MAVLink 1 is unsigned by nature.
    m1 = mav1.MAVLink(None, srcSystem=200, srcComponent=190)
    raw.send(m1.command_long_encode(1, 1, ARM, 0, 1, 0, 0, 0, 0, 0, 0).pack(m1))
    raw.pump(1.0)
    assert raw.acks(ARM) == [] and not armed_now(c)
    # Its peer is served all the same (so an ACK would have reached it).
    assert any(m.get_type() == "HEARTBEAT" for m in raw.msgs), [m.get_type() for m in raw.msgs]

    # An unsigned pymavlink client on the --out link: hears the vehicle, is not obeyed.
    u = sitl.udpin(source_system=252, index=0)
    ready(u)
    u.command_long(ARM, 1)
    assert acks_within(u, ARM, 1.5) == [], "unsigned arm acknowledged"
    assert not armed_now(u) and not armed_now(c)

    # A client signing with the wrong key (accepting what it cannot verify, to listen).
    w = sitl.udpin(source_system=251, index=1)
    ready(w)
    use_key(w, WRONG_KEY, allow_unsigned_callback=lambda _mav, _msg_id: True)
    w.command_long(ARM, 1)
    assert acks_within(w, ARM, 1.5) == [], "wrong-key arm acknowledged"
    assert w.conn.mav.signing.badsig_count > 0  # the vehicle's frames do not verify with it
    assert not armed_now(c)

    # The signed client's own arm, captured as bytes and sent twice on its link, then once
    # more on another link: executed once (replay protection is per stream, across links).
    frame = command_bytes(c.conn.mav, ARM, 1, target=(c.ts, c.tc))
    assert signature(frame) is not None and verifies(frame, KEY)
    c.conn.write(frame)
    time.sleep(0.3)
    c.conn.write(frame)
    acks = acks_within(c, ARM, 1.5)
    raw.send(frame)
    raw.pump(0.7)
    print(f"ACKs for the signed arm sent twice on TCP: {[a.result for a in acks]}; "
          f"the same bytes over UDP: {len(raw.acks(ARM))} ACKs")
    assert [a.result for a in acks] == [ACCEPTED], [a.to_dict() for a in acks]
    assert raw.acks(ARM) == []
    assert armed_now(c)
    assert c.bad == [], f"the signed client got frames that do not verify: {c.bad}"
    arm(c, 0)
    raw.close()


@pytest.mark.parametrize("kind", ["unsigned", "bad", "replayed", "stale"])
def test_each_dropped_kind_is_counted(sitl_factory, kind):
    """One bad frame is the run's first drop: the report names it alone. The frame is a
    REQUEST_MESSAGE, which is harmless when obeyed and answered with an ACK."""
    sitl = sitl_factory()
    c = sitl.tcp()
    ready(c)
    key_vehicle(c)
    raw = RawUdp(sitl)
    req = (mav2.MAV_CMD_REQUEST_MESSAGE, mav2.MAVLINK_MSG_ID_AUTOPILOT_VERSION)
    if kind == "unsigned":
        frames = [command_bytes(packer(None, system=200), *req)]
    elif kind == "bad":
        frames = [command_bytes(packer(WRONG_KEY, link_id=9, system=200), *req)]
    elif kind == "replayed":
        good = command_bytes(packer(KEY, link_id=9, system=200), *req)
        frames = [good, good]
    else:  # a new stream two minutes behind the vehicle's clock
        frames = [command_bytes(packer(KEY, link_id=9, timestamp=ts_now() - 2 * ONE_MINUTE,
                                       system=200), *req)]
    for f in frames:
        raw.send(f)
        raw.pump(0.3)
    report = wait_text(c, "Signing: dropped", prefix=True)
    raw.pump(0.5)
    counts = {k: int(k == kind) for k in ("unsigned", "bad", "replayed", "stale")}
    want = "Signing: dropped {unsigned} unsigned, {bad} bad, {replayed} replayed, {stale} stale"
    assert report.full_text == want.format(**counts), report.full_text
    # Only the replay's first copy was obeyed.
    assert len(raw.acks(req[0])) == (1 if kind == "replayed" else 0), raw.acks(req[0])
    raw.close()


# --------------------------------------------------------------------------- c. zero key


def test_signed_zero_key_turns_signing_off(sitl_factory):
    sitl = sitl_factory()
    c = sitl.tcp()
    ready(c)
    key_vehicle(c)
    key_file = sitl.state_dir / "signing.toml"
    deadline = time.monotonic() + 3
    while not key_file.exists() and time.monotonic() < deadline:
        c.poll()
        time.sleep(0.05)
    assert key_file.exists()

    u = sitl.udpin(source_system=252)
    ready(u)
    # An unsigned zero key is dropped like any unsigned frame: still keyed.
    u.mav.setup_signing_send(u.ts, u.tc, list(ZERO_KEY), 0)
    assert u.recv("STATUSTEXT", 1.5, cond=lambda m: m.text == "Signing off", fail=False) is None
    hb = heartbeat(u)
    assert signature(bytes(hb.get_msgbuf())) is not None
    set_guided(c)  # by the signed client: the arm below is refused for being unsigned only
    u.command_long(ARM, 1)
    assert acks_within(u, ARM, 1.5) == [] and not armed_now(c)

    # The zero key, signed with the current key.
    c.mav.setup_signing_send(c.ts, c.tc, list(ZERO_KEY), 0)
    c.conn.disable_signing()
    off = wait_text(c, "Signing off")
    assert signature(bytes(off.get_msgbuf())) is None, "'Signing off' is sent unsigned"
    for _ in range(3):
        hb = heartbeat(c)
        assert signature(bytes(hb.get_msgbuf())) is None, bytes(hb.get_msgbuf()).hex()
    deadline = time.monotonic() + 3
    while key_file.exists() and time.monotonic() < deadline:
        c.poll()
        time.sleep(0.05)
    assert not key_file.exists(), "signing.toml still there after the zero key"

    # Unsigned commands work again.
    arm(u, 1)
    arm(u, 0)


# --------------------------------------------------------------------------- d. armed


def test_setup_signing_refused_while_armed(sitl):
    c = sitl.tcp()
    ready(c)
    set_guided(c)
    arm(c)
    # Unkeyed and armed: refused, still unsigned.
    c.mav.setup_signing_send(c.ts, c.tc, list(KEY), ts_now())
    st = wait_text(c, ARMED_REFUSAL)
    assert st.severity == mav2.MAV_SEVERITY_ERROR
    assert signature(bytes(heartbeat(c).get_msgbuf())) is None
    arm(c, 0)

    key_vehicle(c)
    arm(c)
    # Keyed and armed: a new key, even signed with the current one, is refused; so is the zero key.
    for key in (OTHER_KEY, ZERO_KEY):
        c.mav.setup_signing_send(c.ts, c.tc, list(key), ts_now())
        st = wait_text(c, ARMED_REFUSAL)
        assert st.severity == mav2.MAV_SEVERITY_ERROR and st._signed
    check_signed_stream(c, KEY, 1.5)  # still the first key
    assert c.bad == [], c.bad
    arm(c, 0)  # and still obeyed


# --------------------------------------------------------------------------- e. MAVProxy


def test_mavproxy_signing_setup_then_arm(sitl, tmp_path):
    obs = sitl.udpin(source_system=254)  # the --out link: the vehicle sends first
    ready(obs)
    mp, _ = start_mavproxy(sitl, tmp_path)
    try:
        mp.expect(r"Detected vehicle \d+:1 on link 0", 20)
        mark = mp.mark()
        mp.send(f"signing setup {PASSPHRASE}")
        mp.expect(r"Setup signing key", 10, since=mark)
        mp.expect(r"Signing on", 10, since=mark)  # the vehicle's STATUSTEXT, as MAVProxy shows it
        on = wait_text(obs, "Signing on")
        assert verifies(bytes(on.get_msgbuf()), KEY), "not signed with SHA-256 of the passphrase"
        use_key(obs, KEY)

        # An unsigned pymavlink client on another link (TCP) cannot arm.
        u = sitl.tcp(source_system=252)
        ready(u)
        u.command_long(mav2.MAV_CMD_DO_SET_MODE, mav2.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, GUIDED)
        u.command_long(ARM, 1)
        assert acks_within(u, ARM, 2.0) == [], "unsigned arm acknowledged"
        hb = heartbeat(obs)
        assert not hb.base_mode & ARMED and hb.custom_mode != GUIDED, hb.to_dict()

        mark = mp.mark()
        mp.send("mode guided")
        heartbeat(obs, 5, cond=lambda h: h.custom_mode == GUIDED)
        mp.send("arm throttle")
        heartbeat(obs, 10, cond=lambda h: h.base_mode & ARMED)
        mp.expect(r"ARMED", 5, since=mark)
        assert "COMPONENT_ARM_DISARM: ACCEPTED" in mp.expect(
            r"Got COMMAND_ACK: COMPONENT_ARM_DISARM: \w+", 5, since=mark).group(0)

        # Nor can the unsigned client disarm it.
        u.command_long(ARM, 0)
        assert acks_within(u, ARM, 1.5) == []
        assert heartbeat(obs).base_mode & ARMED
        check_signed_stream(obs, KEY, 1.5)
        assert obs.bad == [], obs.bad
        mark = mp.mark()
        mp.send("disarm")
        heartbeat(obs, 5, cond=lambda h: not h.base_mode & ARMED)
    finally:
        mp.stop()
        print(f"--- MAVProxy output ---\n{mp.text[-4000:]}")


# --------------------------------------------------------------------------- f. restart


def test_key_survives_a_restart(sitl_factory, tmp_path):
    state = tmp_path / "signing-state"
    s1 = sitl_factory(state_dir=state, wipe=True, label="keyed")
    c = s1.tcp()
    ready(c)
    key_vehicle(c)
    key_file = state / "signing.toml"
    deadline = time.monotonic() + 3
    while not key_file.exists() and time.monotonic() < deadline:
        c.poll()
        time.sleep(0.05)
    assert key_file.exists(), f"no {key_file}: {list(state.iterdir())}"
    mode = stat.S_IMODE(key_file.stat().st_mode)
    assert mode == 0o600, f"signing.toml mode {mode:#o}"
    stored = tomllib.loads(key_file.read_text())
    assert stored["secret_key"] == KEY.hex(), stored
    assert abs(stored["timestamp"] - ts_now()) < 500_000, (stored, ts_now())
    assert not [p for p in state.iterdir() if p.name.startswith("signing") and p != key_file]
    s1.stop()
    stored = tomllib.loads(key_file.read_text())  # as left at exit

    s2 = sitl_factory(state_dir=state, wipe=False, label="restarted")
    u = s2.udpin(source_system=252)
    ready(u)
    hb = heartbeat(u)
    sig = signature(bytes(hb.get_msgbuf()))
    assert sig is not None and verifies(bytes(hb.get_msgbuf()), KEY), "unsigned after restart"
    # ArduPilot restarts the clock a minute past the stored timestamp.
    print(f"stored timestamp {stored['timestamp']}, first HEARTBEAT after restart {sig[1]} "
          f"(+{(sig[1] - stored['timestamp']) / 1e5:.2f} s), wall clock {ts_now()}")
    assert sig[1] >= stored["timestamp"] + ONE_MINUTE
    u.command_long(ARM, 1)
    c = s2.tcp()
    ready(c)
    use_key(c, KEY)
    check_signed_stream(c, KEY, 1.5, ahead_s=65.0)
    assert acks_within(u, ARM, 0.5) == [] and not armed_now(c)
    set_guided(c)
    arm(c)
    arm(c, 0)
    assert stat.S_IMODE(key_file.stat().st_mode) == 0o600


def test_accept_unsigned_endpoint_is_trusted(sitl_factory, request, tmp_path):
    # sitl_factory only for its teardown, which stops every simulator in this list.
    """--accept-unsigned udp:127.0.0.1:PORT: that endpoint's peers are obeyed unsigned, while
    the TCP link still needs signatures."""
    class Trusting(Sitl):
        @property
        def argv(self):
            return super().argv + ["--accept-unsigned", f"udp:127.0.0.1:{self.udp_port}"]

    sitls = request.node._firedrone_sitls
    s = Trusting(request, tmp_path, default_speedup(request), None, True, 0, "trusting")
    sitls.append(s)
    s.start()
    c = s.tcp()
    ready(c)
    key_vehicle(c)
    tcp_u = s.tcp(source_system=252)
    ready(tcp_u)
    tcp_u.command_long(ARM, 1)
    assert acks_within(tcp_u, ARM, 1.5) == []
    trusted = s.udpout(source_system=251)
    ready(trusted)
    set_guided(trusted)
    arm(trusted)
    arm(trusted, 0)
    assert signature(bytes(heartbeat(trusted).get_msgbuf())) is not None, "still signing"


# --------------------------------------------------------------------------- g. --allow-remote


def run_remote(tmp_path: Path, name: str, *extra: str, state: Path | None = None, wait_s: float = 5.0):
    """The binary bound to 0.0.0.0:PORT (TCP) with --out none: its exit code and stderr if it
    ends within wait_s, else None after a signed-or-not HEARTBEAT over 127.0.0.1 (then stopped).
    Returns (code or None, stderr, heartbeat bytes or None)."""
    port = free_port()
    state = state or tmp_path / f"state-{name}"
    state.mkdir(exist_ok=True)
    err_path = tmp_path / f"{name}.stderr"
    argv = [str(sitl_binary()), "run", "--listen", f"tcp:0.0.0.0:{port}", "--out", "none",
            "--allow-remote", "--state-dir", str(state), *extra]
    with open(err_path, "wb") as err:
        proc = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                stderr=err, cwd=str(REPO_ROOT))
    hb = None
    try:
        deadline = time.monotonic() + wait_s
        while time.monotonic() < deadline and proc.poll() is None:
            try:
                conn = mavutil.mavlink_connection(f"tcp:127.0.0.1:{port}", source_system=250,
                                                  retries=1)
            except Exception:  # noqa: BLE001 (not listening yet)
                time.sleep(0.1)
                continue
            try:
                m = conn.recv_match(type="HEARTBEAT", blocking=True,
                                    timeout=max(0.1, deadline - time.monotonic()))
            finally:
                conn.close()
            if m is not None:
                hb = bytes(m.get_msgbuf())
                break
    finally:
        code = proc.poll()
        if code is None:
            proc.terminate()
            try:
                proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout=5)
    return code, err_path.read_text(errors="replace"), hb


def test_allow_remote_needs_a_key(tmp_path):
    t0 = time.monotonic()
    code, err, hb = run_remote(tmp_path, "no-key")
    took = time.monotonic() - t0
    print(f"without a key: exit {code} after {took:.2f} s; stderr: {err.strip()}")
    assert code is not None and code != 0 and hb is None, (code, err)
    assert took < 5.0
    assert "--signing-key" in err and "--insecure" in err, err

    key_file = tmp_path / "key.txt"
    key_file.write_text(PASSPHRASE + "\n")
    state = tmp_path / "state-keyed"
    code, err, hb = run_remote(tmp_path, "keyed", "--signing-key", str(key_file), state=state)
    assert code is None and hb is not None, (code, err)
    assert signature(hb) is not None and verifies(hb, KEY), hb.hex()
    assert "warning" not in err.lower(), err

    # The key it was given is stored: the next start needs no --signing-key.
    code, err, hb = run_remote(tmp_path, "stored", state=state)
    assert code is None and hb is not None and verifies(hb, KEY), (code, err)

    code, err, hb = run_remote(tmp_path, "insecure", "--insecure")
    assert code is None and hb is not None and signature(hb) is None, (code, err)
    assert "warning: --insecure" in err, err
    assert os.path.exists(tmp_path / "state-insecure") and not (
        tmp_path / "state-insecure" / "signing.toml").exists()
