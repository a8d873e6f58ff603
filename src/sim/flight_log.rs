//! The flight log: one CSV row per 10 ms of simulated time, in the paper's frames (z up) and SI
//! units, so that it can be compared with the paper's figures directly.

use std::io::{self, Write};

use nalgebra::Vector3;

use super::fixed::push_fixed;
use super::world::World;
use crate::frames::{paper_body_from_frd, paper_euler_from_attitude, paper_from_ned};

/// Simulated time between rows, µs.
pub const LOG_INTERVAL_US: u64 = 10_000;

pub const COLUMNS: &[&str] = &[
    "t_s",
    "x_m",
    "y_m",
    "z_m",
    "vx_mps",
    "vy_mps",
    "vz_mps",
    "roll_deg",
    "pitch_deg",
    "yaw_deg",
    "p_radps",
    "q_radps",
    "r_radps",
    "w1_radps",
    "w2_radps",
    "w3_radps",
    "w4_radps",
    "thrust_n",
    "mass_kg",
    "u_mps",
    "v_mps",
    "w_mps",
    "x_sp_m",
    "y_sp_m",
    "z_sp_m",
    "yaw_sp_deg",
];

/// What the log shows as the target: position (paper frame, m) and yaw (paper, deg).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoggedTarget {
    pub position_paper: Vector3<f64>,
    pub yaw_paper_deg: f64,
}

/// One row's numbers with their decimals, taken from the world at one moment (cheap); the
/// formatting, which costs more, can then happen elsewhere (the recorder's writer thread).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogRow(pub [(f64, u32); 26]);

impl LogRow {
    pub fn of(world: &World, target: &LoggedTarget) -> Self {
        let s = world.plant().state();
        let af = world.plant().airframe();
        let pos = paper_from_ned(s.position);
        let vel = paper_from_ned(s.velocity);
        let e = paper_euler_from_attitude(&s.attitude);
        let rate = paper_body_from_frd(s.rate);
        let body_velocity = paper_body_from_frd(s.attitude.inverse() * s.velocity);
        let thrust: f64 = s
            .rotor_speed
            .iter()
            .map(|w| af.thrust_coefficient * w * w)
            .sum();
        let w = &s.rotor_speed;
        let sp = target.position_paper;
        let values: [(f64, u32); 26] = [
            (world.time().as_secs_f64(), 3),
            (pos.x, 6),
            (pos.y, 6),
            (pos.z, 6),
            (vel.x, 6),
            (vel.y, 6),
            (vel.z, 6),
            (e.roll.to_degrees(), 5),
            (e.pitch.to_degrees(), 5),
            (e.yaw.to_degrees(), 5),
            (rate.x, 6),
            (rate.y, 6),
            (rate.z, 6),
            (w[0], 4),
            (w[1], 4),
            (w[2], 4),
            (w[3], 4),
            (thrust, 5),
            (af.mass, 4),
            (body_velocity.x, 6),
            (body_velocity.y, 6),
            (body_velocity.z, 6),
            (sp.x, 4),
            (sp.y, 4),
            (sp.z, 4),
            (target.yaw_paper_deg, 4),
        ];
        LogRow(values)
    }
}

pub struct FlightLog<W: Write> {
    out: W,
    line: String,
}

impl<W: Write> FlightLog<W> {
    pub fn new(mut out: W) -> io::Result<Self> {
        writeln!(out, "{}", COLUMNS.join(","))?;
        Ok(Self {
            out,
            line: String::with_capacity(512),
        })
    }

    pub fn row(&mut self, world: &World, target: &LoggedTarget) -> io::Result<()> {
        self.write(&LogRow::of(world, target))
    }

    /// A row taken earlier (`LogRow::of`), formatted and written now.
    pub fn write(&mut self, row: &LogRow) -> io::Result<()> {
        let values = &row.0;

        self.line.clear();
        for (i, (v, decimals)) in values.iter().copied().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            push_fixed(&mut self.line, v, decimals);
        }
        self.line.push('\n');
        self.out.write_all(self.line.as_bytes())
    }

    /// Whatever is buffered reaches the writer's destination.
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }

    pub fn finish(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}
