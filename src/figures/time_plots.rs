//! The figures against time: the paper's Figure 6 (yaw, pitch, roll), Figure 7 (Euler, flight
//! and aerodynamic angles) and the overview (position, rotor speeds, thrust and mass).

use plotters::style::RGBColor;

use super::data::{BODY_VELOCITY, FlightData, MIN_SPEED_MPS, aero_angles, flight_angles};
use super::panel::{Line, Panel, time_figure};
use crate::svg_style::{EVENT, HIT, LINE, WALL};

/// The colours of a panel's first, second, third and fourth line.
const SERIES: [RGBColor; 4] = [LINE, WALL, HIT, EVENT];

/// The Euler angles' columns and names, in the paper's order (yaw, pitch, roll).
const EULER: [(&str, &str); 3] = [
    ("yaw_deg", "yaw ψ"),
    ("pitch_deg", "pitch θ"),
    ("roll_deg", "roll φ"),
];

/// Least span of an angle axis, degrees.
const ANGLE_SPAN: f64 = 2.0;

/// (t, column) for every row.
fn series(d: &FlightData, values: &[f64]) -> Vec<(f64, f64)> {
    d.time()
        .iter()
        .copied()
        .zip(values.iter().copied())
        .collect()
}

fn span(d: &FlightData) -> (f64, f64) {
    let t = d.time();
    let (t0, t1) = (t[0], t[t.len() - 1]);
    if t1 > t0 { (t0, t1) } else { (t0, t0 + 1.0) }
}

impl Panel {
    /// Two lines (the first two colours) from a pair of angles per row.
    fn with_pair(self, t: &[f64], pairs: &[(f64, f64)], labels: [&str; 2]) -> Panel {
        let of = |pick: fn(&(f64, f64)) -> f64| -> Vec<(f64, f64)> {
            t.iter().zip(pairs).map(|(&t, a)| (t, pick(a))).collect()
        };
        self.with(Line::solid(labels[0], SERIES[0], of(|a| a.0)))
            .with(Line::solid(labels[1], SERIES[1], of(|a| a.1)))
    }
}

/// Figure 6: yaw (with its setpoint when the log has it), pitch and roll, a panel each.
pub(super) fn euler(d: &FlightData) -> Result<String, String> {
    let panels: Vec<Panel> = EULER
        .iter()
        .enumerate()
        .map(|(k, (column, name))| {
            let mut p = Panel::new(name.to_string(), format!("{name}, °"), ANGLE_SPAN)
                .with(Line::solid(*name, SERIES[k], series(d, d.req(column))));
            if *column == "yaw_deg"
                && let Some(sp) = d.column("yaw_sp_deg")
            {
                p = p.with(Line::dashed("yaw setpoint", SERIES[3], series(d, sp)));
            }
            p
        })
        .collect();
    time_figure("Fig. 6: yaw, pitch, roll", (900, 720), span(d), &panels)
}

/// Figure 7: the Euler angles, the flight-path angle and course, the angle of attack and
/// sideslip (a note instead when the log has no body velocities).
pub(super) fn angles(d: &FlightData) -> Result<String, String> {
    let mut euler = Panel::new("Euler angles", "Euler angles, °", ANGLE_SPAN);
    for (k, (column, name)) in EULER.iter().enumerate() {
        euler = euler.with(Line::solid(*name, SERIES[k], series(d, d.req(column))));
    }
    let t = d.time();
    let [vx, vy, vz] = [d.req("vx_mps"), d.req("vy_mps"), d.req("vz_mps")];
    let flight: Vec<(f64, f64)> = (0..d.len())
        .map(|i| flight_angles(vx[i], vy[i], vz[i]))
        .collect();
    let flight_panel = Panel::new(
        format!("Flight angles (γ where |V| > {MIN_SPEED_MPS} m/s, χ where the ground speed is)"),
        "flight angles, °",
        ANGLE_SPAN,
    )
    .with_pair(t, &flight, ["flight-path γ", "course χ"]);
    let mut aero = Panel::new(
        format!("Aerodynamic angles (|V| > {MIN_SPEED_MPS} m/s)"),
        "aerodynamic angles, °",
        ANGLE_SPAN,
    );
    match d.all(BODY_VELOCITY) {
        Some([u, v, w]) => {
            let a: Vec<(f64, f64)> = (0..d.len())
                .map(|i| aero_angles(u[i], v[i], w[i]))
                .collect();
            aero = aero.with_pair(t, &a, ["angle of attack α", "sideslip β"]);
        }
        None => {
            aero.empty_note = Some("no body velocity columns (u_mps, v_mps, w_mps)".into());
        }
    }
    time_figure(
        "Fig. 7: Euler, flight and aerodynamic angles",
        (900, 820),
        span(d),
        &[euler, flight_panel, aero],
    )
}

/// The overview: position with its setpoint, the rotor speeds, the total thrust with the mass
/// on an axis of its own.
pub(super) fn overview(d: &FlightData) -> Result<String, String> {
    let mut position = Panel::new("Position", "position, m", 1.0);
    for (k, c) in ["x", "y", "z"].into_iter().enumerate() {
        let column = format!("{c}_m");
        position = position.with(Line::solid(c, SERIES[k], series(d, d.req(&column))));
        if let Some(sp) = d.column(&format!("{c}_sp_m")) {
            position = position.with(Line::dashed(
                format!("{c} setpoint"),
                SERIES[k],
                series(d, sp),
            ));
        }
    }
    let mut rotors = Panel::new("Rotor speeds", "rotor speed, rad/s", 10.0);
    for (k, w) in ["w1_radps", "w2_radps", "w3_radps", "w4_radps"]
        .into_iter()
        .enumerate()
    {
        let label = format!("ω{}", k + 1);
        rotors = rotors.with(Line::solid(label, SERIES[k], series(d, d.req(w))));
    }
    let mut thrust = Panel::new("Total thrust and mass", "thrust, N", 1.0).with(Line::solid(
        "thrust",
        SERIES[0],
        series(d, d.req("thrust_n")),
    ));
    thrust.secondary = Some((
        "mass, kg".into(),
        Line::solid("mass", SERIES[1], series(d, d.req("mass_kg"))),
        0.5,
    ));
    time_figure(
        "Flight overview",
        (900, 880),
        span(d),
        &[position, rotors, thrust],
    )
}
