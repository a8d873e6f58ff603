//! flight.csv's rows as columns, looked up by name (extra columns are ignored, so a log with
//! more columns still draws), and the angles the paper plots that the log does not carry.

/// Columns every figure needs.
pub const REQUIRED: &[&str] = &[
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
    "w1_radps",
    "w2_radps",
    "w3_radps",
    "w4_radps",
    "thrust_n",
    "mass_kg",
];

/// Body velocities (paper frame: x forward, y left, z up): the aerodynamic angles need them.
pub const BODY_VELOCITY: [&str; 3] = ["u_mps", "v_mps", "w_mps"];

/// Below this speed, m/s, the flight-path, course and aerodynamic angles are undefined.
pub const MIN_SPEED_MPS: f64 = 0.1;

/// A flight log's numbers, column by column.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightData {
    header: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl FlightData {
    /// flight.csv's text: a header row naming the columns, then rows of numbers. Refused (with
    /// the row and the column) when a required column is missing, a row has the wrong number of
    /// fields or a field is not a number; an empty log (no row) is refused too.
    pub fn parse(csv: &str) -> Result<Self, String> {
        let mut lines = csv.lines().filter(|l| !l.trim().is_empty());
        let header: Vec<String> = lines
            .next()
            .ok_or("empty: no header row")?
            .split(',')
            .map(|h| h.trim().to_string())
            .collect();
        if let Some(missing) = REQUIRED.iter().find(|c| !header.iter().any(|h| h == *c)) {
            return Err(format!("missing the column `{missing}`"));
        }
        let mut columns = vec![Vec::new(); header.len()];
        for (n, line) in lines.enumerate() {
            let row = n + 2;
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != header.len() {
                return Err(format!(
                    "row {row} has {} fields, the header {}",
                    fields.len(),
                    header.len()
                ));
            }
            for ((field, column), name) in fields.iter().zip(&mut columns).zip(&header) {
                let v: f64 = field.trim().parse().map_err(|_| {
                    format!("row {row}, column `{name}`: `{field}` is not a number")
                })?;
                column.push(v);
            }
        }
        if columns[0].is_empty() {
            return Err("no rows after the header".into());
        }
        Ok(FlightData { header, columns })
    }

    /// The column of that name, if the log has it.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let i = self.header.iter().position(|h| h == name)?;
        Some(&self.columns[i])
    }

    /// A required column (present: `parse` checked).
    pub(super) fn req(&self, name: &str) -> &[f64] {
        debug_assert!(REQUIRED.contains(&name), "{name} is not a required column");
        self.column(name).unwrap_or(&[])
    }

    /// Every named column, if the log has them all.
    pub(super) fn all<const N: usize>(&self, names: [&str; N]) -> Option<[&[f64]; N]> {
        let found: Vec<&[f64]> = names
            .iter()
            .map(|n| self.column(n))
            .collect::<Option<_>>()?;
        found.try_into().ok()
    }

    /// Simulated time, s.
    pub fn time(&self) -> &[f64] {
        self.req("t_s")
    }

    /// Rows.
    pub fn len(&self) -> usize {
        self.time().len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The flight-path angle γ (climb above the horizontal) and the course χ (direction of the
/// ground track from x towards y), degrees, in the paper's z-up frame; NaN where undefined
/// (γ: speed ≤ `MIN_SPEED_MPS`; χ: ground speed ≤ it).
pub fn flight_angles(vx: f64, vy: f64, vz: f64) -> (f64, f64) {
    let ground = vx.hypot(vy);
    let speed = ground.hypot(vz);
    let gamma = if speed > MIN_SPEED_MPS {
        vz.atan2(ground).to_degrees()
    } else {
        f64::NAN
    };
    let chi = if ground > MIN_SPEED_MPS {
        vy.atan2(vx).to_degrees()
    } else {
        f64::NAN
    };
    (gamma, chi)
}

/// The angle of attack α and the sideslip β, degrees, from the body velocity in the paper's
/// body frame (u forward, v left, w up), taken in the aeronautical convention (FRD: α positive
/// with the air from below, β with it from the right); NaN at speeds ≤ `MIN_SPEED_MPS`.
pub fn aero_angles(u: f64, v: f64, w: f64) -> (f64, f64) {
    let (v_right, w_down) = (-v, -w);
    let speed = (u * u + v_right * v_right + w_down * w_down).sqrt();
    if speed <= MIN_SPEED_MPS {
        return (f64::NAN, f64::NAN);
    }
    let alpha = w_down.atan2(u).to_degrees();
    let beta = (v_right / speed).clamp(-1.0, 1.0).asin().to_degrees();
    (alpha, beta)
}
