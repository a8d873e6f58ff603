//! sweep.json: what a sweep folder holds, so that `sweep-merge` can tell whether shards belong
//! together without the scenario at hand.

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::sim::scenario::Scenario;

use crate::sim::scenario::SweepSpec;

/// `--shard I/K`: this machine flies the runs with i mod K = I.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("--shard {s}: expected I/K with 0 ≤ I < K (e.g. 0/4)");
        let (i, k) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse::<u64>().map_err(|_| bad())?,
            k.trim().parse::<u64>().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl Shard {
    /// The run indices of a sweep of `runs` that this shard flies.
    pub fn runs(shard: Option<Shard>, runs: u64) -> Vec<u64> {
        match shard {
            None => (0..runs).collect(),
            Some(s) => (s.index..runs).step_by(s.count as usize).collect(),
        }
    }
}

/// The window the rocket is aimed at, m (for the impacts plot).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WindowSize {
    pub width_m: f64,
    pub height_m: f64,
}

/// The contents of sweep.json.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepMeta {
    /// The simulator that flew it (different versions may fly differently).
    pub firedrone_sitl: String,
    /// The scenario as named on the command line (a shipped name or a path).
    pub scenario: String,
    /// Its `name`.
    pub scenario_name: String,
    /// FNV-1a 64 of the scenario file's text and of every parameter file it flies with, in
    /// order: the same inputs on every machine.
    pub inputs_fnv1a64: String,
    pub seed: u64,
    pub runs: u64,
    /// `NAME=DIST`, in order.
    pub vary: Vec<String>,
    pub window: Option<WindowSize>,
    /// None for a whole sweep (or a merge of all its shards).
    pub shard: Option<Shard>,
}

fn fnv1a64(hash: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *hash ^= u64::from(*b);
        *hash = hash.wrapping_mul(0x0000_0100_0000_01B3);
    }
}

impl SweepMeta {
    /// `scenario_arg` as given; `file` the scenario's file (or built-in path); `extra` the
    /// `--params` overlays.
    pub fn new(
        scenario_arg: &str,
        scenario: &Scenario,
        file: &Path,
        extra: &[PathBuf],
        spec: &SweepSpec,
        shard: Option<Shard>,
    ) -> Result<Self, String> {
        let mut hash = 0xCBF2_9CE4_8422_2325u64;
        for path in std::iter::once(file)
            .chain(scenario.params.iter().map(PathBuf::as_path))
            .chain(extra.iter().map(PathBuf::as_path))
        {
            let text = crate::builtin::read(path)
                .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
            fnv1a64(&mut hash, text.as_bytes());
            fnv1a64(&mut hash, &[0]);
        }
        Ok(Self {
            firedrone_sitl: env!("CARGO_PKG_VERSION").to_string(),
            scenario: scenario_arg.to_string(),
            scenario_name: scenario.name.clone(),
            inputs_fnv1a64: format!("{hash:016x}"),
            seed: spec.seed,
            runs: spec.runs,
            vary: spec.vary_texts(),
            window: scenario.window.map(|w| WindowSize {
                width_m: w.width_m,
                height_m: w.height_m,
            }),
            shard,
        })
    }

    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("sweep.json serialises");
        s.push('\n');
        s
    }

    pub fn from_json(text: &str) -> Result<Self, String> {
        serde_json::from_str(text).map_err(|e| e.to_string())
    }

    /// Why `other` does not belong to the same sweep as `self`, if it does not.
    pub fn mismatch(&self, other: &SweepMeta) -> Option<String> {
        let differs =
            |what: &str, a: String, b: String| (a != b).then(|| format!("{what} {b} ≠ {a}"));
        differs(
            "simulator version",
            self.firedrone_sitl.clone(),
            other.firedrone_sitl.clone(),
        )
        .or_else(|| {
            differs(
                "scenario",
                self.scenario_name.clone(),
                other.scenario_name.clone(),
            )
        })
        .or_else(|| {
            differs(
                "scenario and parameter files (fingerprint)",
                self.inputs_fnv1a64.clone(),
                other.inputs_fnv1a64.clone(),
            )
        })
        .or_else(|| differs("--seed", self.seed.to_string(), other.seed.to_string()))
        .or_else(|| differs("--runs", self.runs.to_string(), other.runs.to_string()))
        .or_else(|| {
            differs(
                "--vary",
                format!("[{}]", self.vary.join(" ")),
                format!("[{}]", other.vary.join(" ")),
            )
        })
    }
}
