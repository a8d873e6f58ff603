//! The `[sweep]` table of a scenario file, as written: the same words as the command line.

use serde::Deserialize;

/// ```toml
/// [sweep]
/// runs = 400
/// seed = 1
/// vary = ["SIM_WIND_SPD=values:0,4,8,12", "SIM_WIND_TURB=uniform:0:2"]
/// ```
/// `--runs`, `--seed` override `runs` and `seed`; `--vary` adds to `vary`, and replaces the
/// entry of a parameter varied in both.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SweepTable {
    pub runs: Option<u64>,
    pub seed: Option<u64>,
    #[serde(default)]
    pub vary: Vec<String>,
}
