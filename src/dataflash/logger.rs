//! The DataFlash logger: called after every physics step, it writes what ArduCopter would log
//! at that moment, at ArduCopter's rates and under its LOG_BITMASK and LOG_DISARMED, into the
//! bytes the caller keeps. Sans-IO and deterministic: time is the vehicle's simulated clock.
//!
//! Rates (ArduCopter.cpp's scheduler and the libraries it calls):
//! - loop rate (SCHED_LOOP_RATE 400 Hz, `loop_rate_logging`): ANG and RATE with bit 0 (fast
//!   attitude), IMU with bit 18 (fast IMU);
//! - 10 Hz (`ten_hz_logging_loop`): ATT always; ANG and RATE with bit 1 (medium attitude) when
//!   bit 0 is off; XKF1 and SIM (`Log_Write_EKF_POS`) when bit 0 is off; RCIN (bit 6), RCOU
//!   (bit 10), PSCN/PSCE/PSCD (bit 5, in modes without a manual throttle);
//! - 10 Hz (`update_altitude`, `update_batt_compass`): CTUN (bit 4), BARO (bit 7, Copter's
//!   barometer log bit), MAG (bit 13), BAT (bit 9);
//! - 25 Hz (`twentyfive_hz_logging`): XKF1 and SIM with bit 0, IMU with bit 7 when bit 18 is off;
//! - each GPS fix (AP_GPS, bit 2);
//! - when they happen: MODE, MSG, EV, ERR, LNCH, ROCK, PARM changes, and CMD (bit 8) when AUTO
//!   starts an item.
//!
//! A log starts (its FMT, UNIT, MULT and FMTU rows, PARM for every parameter, the version, the
//! mode and the mission) when the vehicle arms, or at once with LOG_DISARMED set; LOG_BITMASK 0
//! starts none (AP_Logger_Backend::StartNewLogOK). Periodic messages stop while disarmed;
//! events go on being written once the vehicle has armed (AP_Logger_Backend::ShouldLog).

use std::collections::VecDeque;
use std::io::{self, Write};

use super::catalogue::{self as msg, MESSAGES, MessageDef};
use super::encoder::{Field, encode, write_header};
use super::events::{Happening, Launch, Watch};
use super::records;
use crate::dynamics::{Outcome, sample_flight};
use crate::mavlink::WireItem;
use crate::mavlink::identity::arducopter_mode_number;
use crate::params::PARAMS;
use crate::sim::SimVehicle;
use crate::time::SimTime;
use crate::vehicle::FlightMode;

/// ArduCopter's LOG_BITMASK bits (ArduCopter/defines.h).
pub mod bit {
    pub const ATTITUDE_FAST: u32 = 1 << 0;
    pub const ATTITUDE_MED: u32 = 1 << 1;
    pub const GPS: u32 = 1 << 2;
    pub const CTUN: u32 = 1 << 4;
    pub const NTUN: u32 = 1 << 5;
    pub const RCIN: u32 = 1 << 6;
    pub const IMU: u32 = 1 << 7;
    pub const CMD: u32 = 1 << 8;
    pub const CURRENT: u32 = 1 << 9;
    pub const RCOUT: u32 = 1 << 10;
    pub const COMPASS: u32 = 1 << 13;
    pub const IMU_FAST: u32 = 1 << 18;
}

/// SCHED_LOOP_RATE's default, Hz, as a period.
const LOOP_PERIOD_US: u64 = 2_500;
const TEN_HZ_US: u64 = 100_000;
const TWENTY_FIVE_HZ_US: u64 = 40_000;
/// The rocket's flight is logged at this interval of its flight time, s.
const ROCKET_SAMPLE_S: f64 = 0.02;
/// Rocket rows waiting for their time at most (16 rounds of the longest flight fit).
const MAX_ROCKET_ROWS: usize = 32_768;
/// LNCH's outcome when no facade is defined (the others are `Outcome`'s order).
const OUTCOME_NOT_SCORED: i64 = 4;

/// What the log cannot learn from the vehicle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LogOptions {
    /// Unix time at the vehicle's simulated time 0, µs: GPS rows then carry GPS week and
    /// time (pymavlink dates the log by them). None: week and time 0.
    pub unix_epoch_us: Option<u64>,
}

/// A periodic task's clock: due every `period` of simulated time, on the first step at or
/// after each due time (the average rate is exact whatever the physics step).
#[derive(Clone, Copy, Debug)]
struct Every {
    period_us: u64,
    next: SimTime,
}

impl Every {
    const fn new(period_us: u64) -> Self {
        Self {
            period_us,
            next: SimTime::ZERO,
        }
    }

    fn due(&mut self, now: SimTime) -> bool {
        if now < self.next {
            return false;
        }
        self.next = self.next.after_micros(self.period_us);
        if self.next <= now {
            self.next = now.after_micros(self.period_us);
        }
        true
    }
}

/// Which clocks fired this step.
#[derive(Clone, Copy, Debug)]
struct Due {
    loop_rate: bool,
    ten_hz: bool,
    twenty_five_hz: bool,
}

/// A rocket row waiting for its time.
#[derive(Clone, Copy, Debug)]
struct RocketRow {
    time: SimTime,
    round: u32,
    position: nalgebra::Vector3<f64>,
    velocity: nalgebra::Vector3<f64>,
}

/// One vehicle's DataFlash log, from its start (see the module's documentation).
#[derive(Clone, Debug)]
pub struct DataflashLogger {
    options: LogOptions,
    started: bool,
    logged_armed: bool,
    loop_rate: Every,
    ten_hz: Every,
    twenty_five_hz: Every,
    last_gps: Option<SimTime>,
    watch: Watch,
    happenings: Vec<Happening>,
    mission: Vec<WireItem>,
    params_logged: Vec<f64>,
    rockets: VecDeque<RocketRow>,
    /// Energy drawn from the battery since the logger started, J, and the charge last seen.
    energy_j: f64,
    consumed_mah: Option<f64>,
    buf: Vec<u8>,
    bytes: u64,
    dropped: u64,
}

impl DataflashLogger {
    pub fn new(options: LogOptions) -> Self {
        Self {
            options,
            started: false,
            logged_armed: false,
            loop_rate: Every::new(LOOP_PERIOD_US),
            ten_hz: Every::new(TEN_HZ_US),
            twenty_five_hz: Every::new(TWENTY_FIVE_HZ_US),
            last_gps: None,
            watch: Watch::new(),
            happenings: Vec::new(),
            mission: Vec::new(),
            params_logged: Vec::new(),
            rockets: VecDeque::new(),
            energy_j: 0.0,
            consumed_mah: None,
            buf: Vec::new(),
            bytes: 0,
            dropped: 0,
        }
    }

    /// The mission as it is on the wire (CMD rows carry its command numbers): the items a GCS
    /// uploaded, home first. The log lists them when it starts and when AUTO starts each one.
    pub fn set_mission(&mut self, items: &[WireItem]) {
        self.mission = items.to_vec();
    }

    /// Whether a log has started (its header is written).
    pub fn started(&self) -> bool {
        self.started
    }

    /// Whether the vehicle was armed while logging (LOG_DISARMED 3 discards a log without).
    pub fn logged_armed(&self) -> bool {
        self.logged_armed
    }

    /// Bytes written so far.
    pub fn bytes_written(&self) -> u64 {
        self.bytes
    }

    /// Records dropped because they did not match their format (a defect; 0 in every test).
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// After every physics step: what is due at the vehicle's time, appended to `out`.
    pub fn after_step(&mut self, v: &SimVehicle, out: &mut impl Write) -> io::Result<()> {
        self.step(v);
        self.flush_to(out)
    }

    /// The end of the log: the rest of rockets still in flight (their flight is known), then
    /// what is left in the buffer.
    pub fn finish(&mut self, out: &mut impl Write) -> io::Result<()> {
        if self.started && self.logged_armed {
            while let Some(row) = self.rockets.pop_front() {
                self.put_rocket(&row);
            }
        }
        self.flush_to(out)
    }

    fn flush_to(&mut self, out: &mut impl Write) -> io::Result<()> {
        if !self.buf.is_empty() {
            out.write_all(&self.buf)?;
            self.bytes += self.buf.len() as u64;
            self.buf.clear();
        }
        Ok(())
    }

    fn put(&mut self, def: &MessageDef, fields: &[Field]) {
        if let Err(e) = encode(&mut self.buf, def, fields) {
            debug_assert!(false, "{e}");
            self.dropped += 1;
        }
    }

    fn step(&mut self, v: &SimVehicle) {
        let config = v.config().log;
        let now = v.time();
        let armed = v.autopilot().is_armed();
        let periodic = config.bitmask != 0 && (armed || config.while_disarmed);
        self.track_energy(v);
        self.happenings.clear();
        let mut happenings = std::mem::take(&mut self.happenings);
        self.watch.poll(v, &mut happenings);
        let starting = !self.started && periodic;
        if starting {
            self.start(v);
        }
        self.logged_armed |= self.started && armed;
        let events = self.started && (armed || config.while_disarmed || self.logged_armed);
        for h in &happenings {
            // The first rows already carry the mode the vehicle is in.
            if !(starting && matches!(h, Happening::Mode { .. })) {
                self.happened(v, h, events, config.bitmask);
            }
        }
        self.happenings = happenings;
        while self.rockets.front().is_some_and(|r| r.time <= now) {
            let row = self.rockets.pop_front().expect("a row is waiting");
            if events {
                self.put_rocket(&row);
            }
        }
        let due = Due {
            loop_rate: self.loop_rate.due(now),
            ten_hz: self.ten_hz.due(now),
            twenty_five_hz: self.twenty_five_hz.due(now),
        };
        let bitmask = if self.started && periodic {
            config.bitmask
        } else {
            0
        };
        self.periodic(v, bitmask, due);
        if events && due.ten_hz {
            self.changed_params(v);
        }
    }

    /// The log's first rows.
    fn start(&mut self, v: &SimVehicle) {
        self.started = true;
        let t = records::time(v);
        write_header(&mut self.buf, MESSAGES, v.time().as_micros());
        let defaults = v.default_params();
        self.params_logged = v.params().iter().map(|(_, x)| x).collect();
        for (i, (def, value)) in v.params().iter().enumerate() {
            let fields = [
                t,
                Field::Text(def.mav_name),
                Field::Num(value * def.mav_scale),
                Field::Num(defaults.value(i) * def.mav_scale),
            ];
            self.put(&msg::PARM, &fields);
        }
        let version = concat!(
            "ArduCopter V4.5.0 (firedrone-sitl ",
            env!("CARGO_PKG_VERSION"),
            ")"
        );
        self.put(&msg::MSG, &[t, Field::Text(version)]);
        self.put(&msg::MSG, &[t, Field::Text("Frame: QUAD/X")]);
        let (mode, reason) = self.watch.mode(v);
        self.put_mode(v, mode, reason);
        if v.config().log.bitmask & bit::CMD != 0 {
            for seq in 0..self.mission.len() {
                self.put_command(v, seq);
            }
        }
    }

    fn happened(&mut self, v: &SimVehicle, h: &Happening, events: bool, bitmask: u32) {
        if let Happening::Launch(launch) = h {
            self.queue_rocket(launch);
        }
        if !events {
            return;
        }
        let t = records::time(v);
        match h {
            Happening::Mode { mode, reason } => self.put_mode(v, *mode, *reason),
            Happening::Event(id) => self.put(&msg::EV, &[t, Field::Int(i64::from(*id))]),
            Happening::Error { subsystem, code } => self.put(
                &msg::ERR,
                &[
                    t,
                    Field::Int(i64::from(*subsystem)),
                    Field::Int(i64::from(*code)),
                ],
            ),
            Happening::Text(text) => self.put(&msg::MSG, &[t, Field::Text(text)]),
            Happening::Command(seq) if bitmask & bit::CMD != 0 => self.put_command(v, *seq),
            Happening::Command(_) => {}
            Happening::Launch(launch) => self.put_launch(launch),
        }
    }

    fn put_mode(&mut self, v: &SimVehicle, mode: FlightMode, reason: u8) {
        let number = i64::from(arducopter_mode_number(mode));
        let fields = [
            records::time(v),
            Field::Int(number),
            Field::Int(number),
            Field::Int(i64::from(reason)),
        ];
        self.put(&msg::MODE, &fields);
    }

    /// CMD for mission item `seq`, if the mission has it.
    fn put_command(&mut self, v: &SimVehicle, seq: usize) {
        let Some(item) = self.mission.get(seq).copied() else {
            return;
        };
        let p = item.params.map(|x| Field::Num(f64::from(x)));
        let fields = [
            records::time(v),
            Field::Int(self.mission.len() as i64),
            Field::Int(seq as i64),
            Field::Int(i64::from(item.command)),
            p[0],
            p[1],
            p[2],
            p[3],
            Field::Num(f64::from(item.x) * 1e-7),
            Field::Num(f64::from(item.y) * 1e-7),
            Field::Num(f64::from(item.z)),
            Field::Int(i64::from(item.frame)),
        ];
        self.put(&msg::CMD, &fields);
    }

    fn put_launch(&mut self, launch: &Launch) {
        let r = &launch.round;
        let mass = |m: Option<super::events::MassProperties>| {
            m.map_or([f64::NAN; 4], |m| {
                [m.mass, m.inertia.x, m.inertia.y, m.inertia.z]
            })
        };
        let (before, after) = (mass(launch.before), mass(launch.after));
        let outcome = r.impact.map_or(OUTCOME_NOT_SCORED, |i| match i.outcome {
            Outcome::ThroughWindow => 0,
            Outcome::HitWall => 1,
            Outcome::HitGround => 2,
            Outcome::Missed => 3,
        });
        let miss = r.impact.and_then(|i| i.miss_distance).unwrap_or(f64::NAN);
        let fields = [
            Field::Int(launch.time.as_micros() as i64),
            Field::Int(i64::from(r.round)),
            Field::Num(before[0]),
            Field::Num(after[0]),
            Field::Num(before[1]),
            Field::Num(before[2]),
            Field::Num(before[3]),
            Field::Num(after[1]),
            Field::Num(after[2]),
            Field::Num(after[3]),
            Field::Num(r.tilt.to_degrees()),
            Field::Num(r.speed),
            Field::Num(miss),
            Field::Int(outcome),
        ];
        self.put(&msg::LNCH, &fields);
    }

    /// The rocket's flight from the muzzle to where it ended, to be logged as time reaches it.
    fn queue_rocket(&mut self, launch: &Launch) {
        let r = &launch.round;
        let until = r.impact.map_or(f64::INFINITY, |i| i.time);
        let at = |t: f64| launch.time.after_micros((t * 1e6).round() as u64);
        let mut rows: Vec<RocketRow> = sample_flight(&r.shot, until, ROCKET_SAMPLE_S)
            .into_iter()
            .map(|(t, position, velocity)| RocketRow {
                time: at(t),
                round: r.round,
                position,
                velocity,
            })
            .collect();
        if let Some(i) = r.impact {
            rows.push(RocketRow {
                time: at(i.time),
                round: r.round,
                position: i.point,
                velocity: nalgebra::Vector3::repeat(f64::NAN),
            });
        }
        let room = MAX_ROCKET_ROWS.saturating_sub(self.rockets.len());
        self.rockets.extend(rows.into_iter().take(room));
        // Rounds in flight together interleave by time.
        self.rockets.make_contiguous().sort_by_key(|r| r.time);
    }

    fn put_rocket(&mut self, row: &RocketRow) {
        let mut fields = vec![
            Field::Int(row.time.as_micros() as i64),
            Field::Int(i64::from(row.round)),
        ];
        fields.extend(records::xyz(&row.position));
        fields.extend(records::xyz(&row.velocity));
        self.put(&msg::ROCK, &fields);
    }

    /// Energy drawn: the monitor's voltage times the charge used each step.
    fn track_energy(&mut self, v: &SimVehicle) {
        let b = v.battery();
        let before = self.consumed_mah.replace(b.consumed_mah);
        let used_mah = b.consumed_mah - before.unwrap_or(b.consumed_mah);
        self.energy_j += b.voltage_v * used_mah * 3.6;
    }

    /// PARM for each parameter whose value changed since it was last logged.
    fn changed_params(&mut self, v: &SimVehicle) {
        let t = records::time(v);
        let defaults = v.default_params();
        for (i, (def, value)) in v.params().iter().enumerate() {
            if self
                .params_logged
                .get(i)
                .is_some_and(|x| x.to_bits() == value.to_bits())
            {
                continue;
            }
            if let Some(slot) = self.params_logged.get_mut(i) {
                *slot = value;
            }
            let fields = [
                t,
                Field::Text(def.mav_name),
                Field::Num(value * def.mav_scale),
                Field::Num(defaults.value(i) * def.mav_scale),
            ];
            self.put(&msg::PARM, &fields);
        }
        debug_assert_eq!(self.params_logged.len(), PARAMS.len());
    }

    /// The periodic messages due now, under `bitmask` (0: none).
    fn periodic(&mut self, v: &SimVehicle, bitmask: u32, due: Due) {
        let on = |b: u32| bitmask & b != 0;
        let fast = on(bit::ATTITUDE_FAST);
        if due.loop_rate {
            if fast {
                self.attitude_control(v);
            }
            if on(bit::IMU_FAST) {
                self.put_imu(v);
            }
        }
        if due.ten_hz && bitmask != 0 {
            self.ten_hz_rows(v, bitmask);
        }
        if due.twenty_five_hz {
            if fast {
                self.ekf_pos(v);
            }
            if on(bit::IMU) && !on(bit::IMU_FAST) {
                self.put_imu(v);
            }
        }
        if let Some(fix) = v.world().sensors().last_fix() {
            let fresh = self.last_gps.replace(fix.measured_at) != Some(fix.measured_at);
            if fresh
                && on(bit::GPS)
                && let Some(fields) = records::gps(v, self.gps_unix_us(v))
            {
                self.put(&msg::GPS, &fields);
            }
        }
    }

    fn ten_hz_rows(&mut self, v: &SimVehicle, bitmask: u32) {
        let on = |b: u32| bitmask & b != 0;
        let fast = on(bit::ATTITUDE_FAST);
        self.put(&msg::ATT, &records::att(v));
        if on(bit::ATTITUDE_MED) && !fast {
            self.attitude_control(v);
        }
        if !fast {
            self.ekf_pos(v);
        }
        if on(bit::RCIN) {
            self.put(&msg::RCIN, &records::rcin(v));
        }
        if on(bit::RCOUT) {
            self.put(&msg::RCOU, &records::rcou(v));
        }
        if on(bit::NTUN) && v.autopilot().mode() != FlightMode::Stabilize {
            for (def, fields) in [msg::PSCN, msg::PSCE, msg::PSCD]
                .iter()
                .zip(records::psc(v))
            {
                self.put(def, &fields);
            }
        }
        if on(bit::CTUN) {
            self.put(&msg::CTUN, &records::ctun(v));
        }
        if on(bit::IMU) {
            self.put(&msg::BARO, &records::baro(v));
        }
        if on(bit::COMPASS)
            && let Some(fields) = records::mag(v)
        {
            self.put(&msg::MAG, &fields);
        }
        if on(bit::CURRENT)
            && let Some(fields) = records::bat(v, self.energy_j)
        {
            self.put(&msg::BAT, &fields);
        }
    }

    /// ANG and RATE (Copter::Log_Write_Attitude and Log_Write_Rate).
    fn attitude_control(&mut self, v: &SimVehicle) {
        self.put(&msg::ANG, &records::ang(v));
        self.put(&msg::RATE, &records::rate(v));
    }

    /// XKF1 and SIM (Copter::Log_Write_EKF_POS: AP_AHRS::Log_Write).
    fn ekf_pos(&mut self, v: &SimVehicle) {
        self.put(&msg::XKF1, &records::xkf1(v));
        self.put(&msg::SIM, &records::sim(v));
    }

    fn put_imu(&mut self, v: &SimVehicle) {
        if let Some(fields) = records::imu(v) {
            self.put(&msg::IMU, &fields);
        }
    }

    fn gps_unix_us(&self, v: &SimVehicle) -> Option<u64> {
        self.options
            .unix_epoch_us
            .map(|epoch| epoch + v.time().as_micros())
    }
}
