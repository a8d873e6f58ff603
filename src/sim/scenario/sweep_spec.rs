//! What a sweep varies: `NAME=DIST` as given on the command line (`--vary`) or in a scenario's
//! `[sweep]` table, checked against the parameter registry before anything flies. The scenario
//! file owns the `[sweep]` table, so its words are parsed and checked here, when the scenario
//! loads; `crate::sweep` flies what they say.
//!
//! NAME is a MAVLink name (value in MAVLink units, e.g. `WPNAV_SPEED` in cm/s) or a file key
//! (value in file units). DIST is
//! - `uniform:A:B`: A ≤ x < B, both within the parameter's range;
//! - `normal:MEAN:SD`: MEAN within the range, SD > 0; draws outside the range are drawn again
//!   (a normal truncated to the range, never clamped onto a bound); refused when less than 1 %
//!   of the normal lies inside the range;
//! - `values:A,B,C`: not random: run i takes `values[i mod len]`. With several `values:`
//!   parameters the first cycles fastest and each next one advances when the ones before it
//!   have gone round (a full grid every product-of-lengths runs).
//!
//! Random draws are rounded to 6 significant digits before they are flown, so that runs.csv
//! holds exactly the value each run used.

use crate::params::{Key, PARAMS, ParamSet, VehicleConfig, linked, resolve};

use super::file::SweepTable;

/// Runs when neither `--runs` nor `[sweep] runs` says.
pub const DEFAULT_RUNS: u64 = 100;
/// Seed when neither `--seed` nor `[sweep] seed` says.
pub const DEFAULT_SEED: u64 = 1;
/// At most this many runs: every run of a sweep gets a different `SIM_SEED` (24 bits).
pub const MAX_RUNS: u64 = 1 << 24;

const DIST_HELP: &str = "uniform:A:B, normal:MEAN:SD or values:A,B,C";

#[derive(Clone, Debug, PartialEq)]
pub enum Dist {
    Uniform { low: f64, high: f64 },
    Normal { mean: f64, sd: f64 },
    Values(Vec<f64>),
}

/// One varied parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Vary {
    /// The name as given (a MAVLink name or a file key): the runs.csv column.
    pub name: String,
    /// The distribution as given (`uniform:0:12`).
    pub dist_text: String,
    pub dist: Dist,
    /// Registry index.
    pub index: usize,
    /// Factor from the name's units to file units.
    pub to_file: f64,
}

/// A whole sweep: how many runs, the seed, what is varied (in the order given).
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSpec {
    pub runs: u64,
    pub seed: u64,
    pub vary: Vec<Vary>,
}

fn number(s: &str, what: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("{what} `{s}` is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{what} `{s}` must be finite"))
    }
}

impl Dist {
    /// `uniform:A:B`, `normal:MEAN:SD` or `values:A,B,C`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let (kind, rest) = text
            .split_once(':')
            .ok_or_else(|| format!("bad distribution `{text}`: expected {DIST_HELP}"))?;
        match kind {
            "uniform" => {
                let parts: Vec<&str> = rest.split(':').collect();
                let [a, b] = parts[..] else {
                    return Err(format!(
                        "bad distribution `{text}`: uniform takes two numbers, uniform:A:B"
                    ));
                };
                let (low, high) = (number(a, "A")?, number(b, "B")?);
                if low >= high {
                    return Err(format!(
                        "bad distribution `{text}`: A must be below B (for one value, values:{a})"
                    ));
                }
                Ok(Dist::Uniform { low, high })
            }
            "normal" => {
                let parts: Vec<&str> = rest.split(':').collect();
                let [m, s] = parts[..] else {
                    return Err(format!(
                        "bad distribution `{text}`: normal takes two numbers, normal:MEAN:SD"
                    ));
                };
                let (mean, sd) = (number(m, "MEAN")?, number(s, "SD")?);
                if sd <= 0.0 {
                    return Err(format!("bad distribution `{text}`: SD must be > 0"));
                }
                Ok(Dist::Normal { mean, sd })
            }
            "values" => {
                let values = rest
                    .split(',')
                    .map(|v| number(v, "value"))
                    .collect::<Result<Vec<_>, _>>()
                    .map_err(|e| format!("bad distribution `{text}`: {e}"))?;
                Ok(Dist::Values(values))
            }
            other => Err(format!(
                "bad distribution `{text}`: unknown kind `{other}` (expected {DIST_HELP})"
            )),
        }
    }

    /// The values to probe when checking that the draws can fly (name's units): the bounds,
    /// a point inside, every listed value.
    fn probes(&self) -> Vec<f64> {
        match self {
            Dist::Uniform { low, high } => vec![*low, low + (high - low) * 0.381_966, *high],
            Dist::Normal { mean, sd } => {
                vec![mean - 2.0 * sd, mean + 0.381_966 * sd, mean + 2.0 * sd]
            }
            Dist::Values(v) => v.clone(),
        }
    }
}

/// Φ, the standard normal distribution function (Abramowitz and Stegun 7.1.26, |error| < 1.5e-7).
fn normal_cdf(x: f64) -> f64 {
    let z = x.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * z);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erf = 1.0 - poly * (-z * z).exp();
    if x >= 0.0 {
        0.5 * (1.0 + erf)
    } else {
        0.5 * (1.0 - erf)
    }
}

impl Vary {
    /// `NAME=DIST`, checked: the parameter exists, the distribution is well formed, and its
    /// bounds (uniform), mean (normal) or values lie in the parameter's range.
    pub fn parse(arg: &str) -> Result<Self, String> {
        let fail = |m: String| format!("--vary {arg}: {m}");
        let (name, dist_text) = arg.split_once('=').ok_or_else(|| {
            fail(format!(
                "expected NAME=DIST, with DIST one of {DIST_HELP} (e.g. SIM_WIND_SPD=uniform:0:12)"
            ))
        })?;
        let (name, dist_text) = (name.trim(), dist_text.trim());
        let (index, to_file) = resolve(name).ok_or_else(|| {
            fail(format!(
                "unknown parameter `{name}` (a MAVLink name such as SIM_WIND_SPD or a file key \
                 such as wind.speed_mps; `firedrone-sitl params` lists them){}",
                crate::params::any_name_hint(name)
            ))
        })?;
        if index == Key::SENSORS_SEED.index() {
            return Err(fail(
                "SIM_SEED is not varied: every run gets its own, derived from --seed and the run \
                 number"
                    .into(),
            ));
        }
        let dist = Dist::parse(dist_text).map_err(fail)?;
        let def = &PARAMS[index];
        let in_range = |what: &str, v: f64| {
            let file = v * to_file;
            def.check(file).map_err(|reason| {
                let units = if to_file == 1.0 {
                    String::new()
                } else {
                    format!(
                        " ({} {} in the file's units)",
                        crate::params::format_number(file),
                        def.unit
                    )
                };
                fail(format!(
                    "out of range: {what} = {v}{units}: {name} {reason}"
                ))
            })
        };
        match &dist {
            Dist::Uniform { low, high } => {
                in_range("A", *low)?;
                in_range("B", *high)?;
            }
            Dist::Normal { mean, sd } => {
                in_range("MEAN", *mean)?;
                let lo = (def.min / to_file - mean) / sd;
                let hi = (def.max / to_file - mean) / sd;
                let inside = normal_cdf(hi) - normal_cdf(lo);
                if inside < 0.01 {
                    return Err(fail(format!(
                        "out of range: only {:.2} % of normal:{mean}:{sd} lies in {name}'s range {} \
                         (draws outside it are drawn again): make SD smaller",
                        inside * 100.0,
                        def.range()
                    )));
                }
            }
            Dist::Values(values) => {
                for (k, v) in values.iter().enumerate() {
                    in_range(&format!("value {}", k + 1), *v)?;
                }
            }
        }
        Ok(Vary {
            name: name.to_string(),
            dist_text: dist_text.to_string(),
            dist,
            index,
            to_file,
        })
    }

    /// `NAME=DIST` as given.
    pub fn text(&self) -> String {
        format!("{}={}", self.name, self.dist_text)
    }

    /// The parameter's range in the name's units: (low, high).
    pub fn range(&self) -> (f64, f64) {
        let def = &PARAMS[self.index];
        (def.min / self.to_file, def.max / self.to_file)
    }

    /// Whether this and `other` set the same parameter (also under its other name).
    fn same_parameter(&self, other: usize) -> bool {
        self.index == other || linked(self.index, 0.0).is_some_and(|(i, _)| i == other)
    }
}

impl SweepSpec {
    /// The `[sweep]` table of a scenario file, with the defaults for what it leaves out.
    pub fn from_table(table: &SweepTable) -> Result<Self, String> {
        Self::build(table, None, None, &[])
    }

    /// The table (if any) with the command line's `--runs`, `--seed` and `--vary` applied:
    /// the command line wins; `--vary` adds a parameter or replaces the table's entry for it.
    pub fn build(
        table: &SweepTable,
        runs: Option<u64>,
        seed: Option<u64>,
        vary: &[String],
    ) -> Result<Self, String> {
        let runs = runs.or(table.runs).unwrap_or(DEFAULT_RUNS);
        if !(1..=MAX_RUNS).contains(&runs) {
            return Err(format!(
                "--runs {runs}: must be 1 to {MAX_RUNS} (each run gets a different 24-bit SIM_SEED)"
            ));
        }
        let seed = seed.or(table.seed).unwrap_or(DEFAULT_SEED);
        let mut out: Vec<Vary> = Vec::new();
        for arg in &table.vary {
            let v = Vary::parse(arg)?;
            if out.iter().any(|o| o.same_parameter(v.index)) {
                return Err(format!("--vary {arg}: {} is varied twice", v.name));
            }
            out.push(v);
        }
        let from_table = out.len();
        for arg in vary {
            let v = Vary::parse(arg)?;
            if let Some(k) = out[..from_table]
                .iter()
                .position(|o| o.same_parameter(v.index))
            {
                out[k] = v;
                continue;
            }
            if out.iter().any(|o| o.same_parameter(v.index)) {
                return Err(format!("--vary {arg}: {} is varied twice", v.name));
            }
            out.push(v);
        }
        Ok(Self {
            runs,
            seed,
            vary: out,
        })
    }

    /// Whether the vehicle accepts what the draws can give, on top of `base`: each probe value
    /// of each varied parameter alone (whole numbers, cross-parameter rules), then every corner
    /// (each parameter at its lowest or highest probe; up to 10 parameters). The reason names
    /// the draw that the vehicle would refuse.
    pub fn check_flyable(&self, base: &ParamSet) -> Result<(), String> {
        let origin = std::path::Path::new("<sweep draw>");
        let try_set = |assign: &[(usize, f64)]| -> Result<(), String> {
            let mut p = base.clone();
            for &(k, v) in assign {
                let vary = &self.vary[k];
                p.set(vary.index, v * vary.to_file, origin)?;
            }
            VehicleConfig::from_params(&p)
                .map(|_| ())
                .map_err(|e| e.to_string())
        };
        let clip = |vary: &Vary, v: f64| {
            let (lo, hi) = vary.range();
            match vary.dist {
                Dist::Normal { .. } => v.clamp(lo, hi),
                _ => v,
            }
        };
        for (k, vary) in self.vary.iter().enumerate() {
            for v in vary.dist.probes() {
                let v = clip(vary, v);
                if PARAMS[vary.index].check(v * vary.to_file).is_err() {
                    continue; // a normal's probe at an exclusive bound: never drawn
                }
                try_set(&[(k, v)]).map_err(|reason| {
                    format!(
                        "--vary {}: a draw of {} = {v} cannot fly: {reason}",
                        vary.text(),
                        vary.name
                    )
                })?;
            }
        }
        if self.vary.len() >= 2 && self.vary.len() <= 10 {
            let ends: Vec<(f64, f64)> = self
                .vary
                .iter()
                .map(|vary| {
                    let ok = |v: &f64| PARAMS[vary.index].check(v * vary.to_file).is_ok();
                    let p: Vec<f64> = vary
                        .dist
                        .probes()
                        .into_iter()
                        .map(|v| clip(vary, v))
                        .filter(ok)
                        .collect();
                    let lo = p.iter().copied().fold(f64::INFINITY, f64::min);
                    let hi = p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                    (lo, hi)
                })
                .collect();
            for corner in 0u32..(1 << self.vary.len()) {
                let assign: Vec<(usize, f64)> = ends
                    .iter()
                    .enumerate()
                    .map(|(k, &(lo, hi))| (k, if corner >> k & 1 == 1 { hi } else { lo }))
                    .collect();
                try_set(&assign).map_err(|reason| {
                    let what: Vec<String> = assign
                        .iter()
                        .map(|&(k, v)| format!("{} = {v}", self.vary[k].name))
                        .collect();
                    format!(
                        "the draws {} cannot fly together: {reason}",
                        what.join(", ")
                    )
                })?;
            }
        }
        Ok(())
    }

    /// The `--vary` texts, in order.
    pub fn vary_texts(&self) -> Vec<String> {
        self.vary.iter().map(Vary::text).collect()
    }

    /// Whether a parameter (registry index) is varied, under either of its names.
    pub fn varies(&self, index: usize) -> bool {
        self.vary.iter().any(|v| v.same_parameter(index))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_cdf_is_close() {
        assert!((normal_cdf(0.0) - 0.5).abs() < 1e-7);
        assert!((normal_cdf(1.959_964) - 0.975).abs() < 1e-6);
        assert!((normal_cdf(-1.0) - 0.158_655_25).abs() < 1e-6);
    }
}
