"""Three pymavlink clients at once: TCP, UDP (to --listen udp) and UDP in (on --out)."""

from __future__ import annotations

import time

from pymavlink import mavutil

mavlink = mavutil.mavlink

MSG_AUTOPILOT_VERSION = 148
WINDOW_S = 4.0


def three_clients(sitl):
    clients = [sitl.tcp(source_system=255), sitl.udpout(source_system=254),
               sitl.udpin(source_system=253)]
    for c in clients:
        c.wait_heartbeat(timeout=10)
    return clients


def test_three_clients_get_heartbeat_and_attitude(sitl):
    clients = three_clients(sitl)
    for c in clients:
        c.set_message_interval(mavlink.MAVLINK_MSG_ID_ATTITUDE, 10)
    # Let the requests take effect, then count over a fixed window on all three at once.
    t_settle = time.monotonic() + 1.0
    while time.monotonic() < t_settle:
        for c in clients:
            c.gcs_heartbeat()
            c.poll()
        time.sleep(0.01)

    counts = {c.name: {"HEARTBEAT": 0, "ATTITUDE": 0} for c in clients}
    t_end = time.monotonic() + WINDOW_S
    while time.monotonic() < t_end:
        for c in clients:
            c.gcs_heartbeat()
            for m in c.poll():
                t = m.get_type()
                if t in ("HEARTBEAT", "ATTITUDE") and m.get_srcComponent() == 1:
                    counts[c.name][t] += 1
        time.sleep(0.005)

    for name, k in counts.items():
        hb_hz = k["HEARTBEAT"] / WINDOW_S
        att_hz = k["ATTITUDE"] / WINDOW_S
        assert k["HEARTBEAT"] >= 3, f"{name}: {k['HEARTBEAT']} HEARTBEATs in {WINDOW_S} s ({hb_hz:.2f} Hz)"
        assert att_hz >= 5.0, f"{name}: ATTITUDE at {att_hz:.2f} Hz ({k['ATTITUDE']} in {WINDOW_S} s), want >= 5"


def test_request_message_acked_to_each_sender(sitl):
    clients = three_clients(sitl)
    for i, c in enumerate(clients):
        others = [o for j, o in enumerate(clients) if j != i]
        for o in others:
            o.poll()  # drop what is queued
        c.command_long(mavlink.MAV_CMD_REQUEST_MESSAGE, MSG_AUTOPILOT_VERSION)
        got_ack = None
        got_version = None
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline and (got_ack is None or got_version is None):
            m = c.recv(("COMMAND_ACK", "AUTOPILOT_VERSION"), max(0.05, deadline - time.monotonic()),
                       fail=False)
            if m is None:
                break
            if m.get_type() == "COMMAND_ACK" and m.command == mavlink.MAV_CMD_REQUEST_MESSAGE:
                got_ack = m
            elif m.get_type() == "AUTOPILOT_VERSION":
                got_version = m
        assert got_ack is not None, (
            f"{c.name}: no COMMAND_ACK for REQUEST_MESSAGE(148) in 5 s; saw {c.seen_summary()}"
        )
        assert got_ack.result == mavlink.MAV_RESULT_ACCEPTED, f"{c.name}: ack result {got_ack.result}"
        # MAVLink 2 ack extensions: addressed to the sender (0 = not filled in, allowed).
        if getattr(got_ack, "target_system", 0):
            assert got_ack.target_system == c.conn.mav.srcSystem, (
                f"{c.name}: ack target_system {got_ack.target_system}, sender is {c.conn.mav.srcSystem}"
            )
        assert got_version is not None, f"{c.name}: no AUTOPILOT_VERSION in 5 s; saw {c.seen_summary()}"
        caps = got_version.capabilities
        assert caps & mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2, (
            f"{c.name}: AUTOPILOT_VERSION.capabilities {caps:#x} lacks MAVLINK2 ({mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2:#x})"
        )

        # The ack goes to the sender only: the other two clients must not get one.
        t_end = time.monotonic() + 1.0
        stray = []
        while time.monotonic() < t_end:
            for o in others:
                o.gcs_heartbeat()
                for m in o.poll():
                    if m.get_type() == "COMMAND_ACK" and m.command == mavlink.MAV_CMD_REQUEST_MESSAGE:
                        stray.append((o.name, m.to_dict()))
            time.sleep(0.01)
        assert not stray, f"COMMAND_ACK for {c.name}'s REQUEST_MESSAGE also reached: {stray}"
