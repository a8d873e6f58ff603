"""The launcher from pymavlink, by number (the commands are plain COMMAND_LONG ids, so a client
without the firedrone dialect can fire): arm the vehicle, take off, arm the launcher, fire, and
see the result in COMMAND_ACK, NAMED_VALUE_INT and STATUSTEXT. A retransmission fires once."""

from __future__ import annotations

from pymavlink import mavutil

mavlink = mavutil.mavlink
FIRE = 50000
ARM_LAUNCHER = 50001


def named_value(c, name, timeout=5.0, cond=None):
    m = c.recv("NAMED_VALUE_INT", timeout,
               cond=lambda m: m.name == name and (cond is None or cond(m.value)),
               what=f"NAMED_VALUE_INT {name}")
    return m.value


def command(c, cmd, *params, confirmation=0):
    """Sends a COMMAND_LONG; returns its ACK's result and the STATUSTEXTs that came with it
    (a refusal's reason comes just before its ACK)."""
    c.command_long(cmd, *params, confirmation=confirmation)
    texts = []
    while True:
        m = c.recv(("COMMAND_ACK", "STATUSTEXT"), 5, what=f"COMMAND_ACK for {cmd}")
        if m.get_type() == "STATUSTEXT":
            texts.append(m.text)
        elif m.command == cmd:
            # Texts queued as events follow within the next telemetry poll.
            late = c.recv("STATUSTEXT", 0.3, fail=False)
            if late is not None:
                texts.append(late.text)
            return m.result, texts


def test_pymavlink_fires_by_number(sitl):
    c = sitl.tcp()
    c.wait_heartbeat()
    assert named_value(c, "ROCKETS") == 1
    assert named_value(c, "LNCH_ARM") == 0

    # On the ground the launcher refuses to arm, and says why.
    result, texts = command(c, ARM_LAUNCHER, 1)
    assert result == mavlink.MAV_RESULT_DENIED
    assert any("Launcher: vehicle not armed" in t for t in texts), texts

    c.conn.set_mode("GUIDED")
    c.conn.arducopter_arm()
    c.conn.motors_armed_wait()
    c.command_long(mavlink.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, 5)
    assert c.wait_ack(mavlink.MAV_CMD_NAV_TAKEOFF).result == mavlink.MAV_RESULT_ACCEPTED
    c.recv("GLOBAL_POSITION_INT", 40, cond=lambda m: m.relative_alt >= 4900, what="5 m reached")
    c.recv("LOCAL_POSITION_NED", 20, cond=lambda m: abs(m.vz) < 0.05 and abs(m.z + 5) < 0.1, what="settled")

    assert command(c, ARM_LAUNCHER, 1)[0] == mavlink.MAV_RESULT_ACCEPTED
    assert named_value(c, "LNCH_ARM", cond=lambda v: v == 1) == 1

    result, texts = command(c, FIRE, 0)
    assert result == mavlink.MAV_RESULT_ACCEPTED
    result, more = command(c, FIRE, 0, confirmation=1)  # a GCS retransmission
    assert result == mavlink.MAV_RESULT_ACCEPTED
    texts += more
    assert sum("fired" in t for t in texts) == 1, texts
    assert any("Rocket 1 fired, 0 left" in t for t in texts), texts
    assert named_value(c, "ROCKETS", cond=lambda v: v == 0) == 0
    assert named_value(c, "LNCH_ARM", cond=lambda v: v == 0) == 0, "safe after the last round"

    # The magazine is empty: the next fire is refused.
    result, texts = command(c, FIRE, 0)
    assert result == mavlink.MAV_RESULT_DENIED
    assert any("Fire:" in t for t in texts), texts
