<?xml version="1.0"?>
<!-- The firedrone dialect: ardupilotmega.xml (which includes common.xml), as ArduCopter speaks,
     plus the rocket launcher. Command ids 50000-50001 and message id 50100 are unused in every
     dialect the mavlink crate ships (tests/dialect.rs).
     Clients without this dialect can still send the commands as plain COMMAND_LONG ids and
     read the launcher state from NAMED_VALUE_INT ROCKETS / LNCH_ARM. -->
<mavlink>
  <include>ardupilotmega.xml</include>
  <version>3</version>
  <dialect>0</dialect>
  <enums>
    <enum name="MAV_CMD">
      <entry value="50000" name="MAV_CMD_DO_FIRE_ROCKET" hasLocation="false" isDestination="false">
        <description>Fire one rocket from the launcher. Refused (DENIED, with a STATUSTEXT saying why) unless the launcher is armed and the vehicle is steady (speed at most LNCH_MAX_SPD, tilt at most LNCH_MAX_TILT). Executed once even if retransmitted. The launcher goes safe after the last round.</description>
        <param index="1" label="Tube" minValue="0" increment="1">Tube to fire: 0 = the next loaded one.</param>
        <param index="2">Reserved (0).</param>
        <param index="3">Reserved (0).</param>
        <param index="4">Reserved (0).</param>
        <param index="5">Reserved (0).</param>
        <param index="6">Reserved (0).</param>
        <param index="7">Reserved (0).</param>
      </entry>
      <entry value="50001" name="MAV_CMD_DO_ARM_LAUNCHER" hasLocation="false" isDestination="false">
        <description>Arm the rocket launcher or make it safe. Arming needs the vehicle armed and airborne and a round loaded; otherwise DENIED, with a STATUSTEXT saying which condition failed.</description>
        <param index="1" label="Arm" minValue="0" maxValue="1" increment="1">1: arm, 0: safe.</param>
        <param index="2">Reserved (0).</param>
        <param index="3">Reserved (0).</param>
        <param index="4">Reserved (0).</param>
        <param index="5">Reserved (0).</param>
        <param index="6">Reserved (0).</param>
        <param index="7">Reserved (0).</param>
      </entry>
    </enum>
  </enums>
  <messages>
    <message id="50100" name="LAUNCHER_STATUS">
      <description>State of the rocket launcher and the result of the last launch.</description>
      <field type="uint64_t" name="last_launch_usec" units="us">Time of the last launch since boot (0: none yet).</field>
      <field type="float" name="impact_x" units="m">Last impact point, local NED north (NaN: not scored).</field>
      <field type="float" name="impact_y" units="m">Last impact point, local NED east (NaN: not scored).</field>
      <field type="float" name="impact_z" units="m">Last impact point, local NED down (NaN: not scored).</field>
      <field type="float" name="miss_distance" units="m">Distance of the last impact from the window centre (NaN: not scored).</field>
      <field type="uint8_t" name="rounds_loaded">Rockets in the magazine.</field>
      <field type="uint8_t" name="armed">1 when the launcher is armed.</field>
      <field type="uint8_t" name="through_window">1 when the last rocket went through the window.</field>
    </message>
  </messages>
</mavlink>
