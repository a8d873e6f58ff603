//! Varied parameters that cannot act in the scenario's world, refused before anything flies:
//! a sweep of them would give identical rows, and a flat hit-rate chart that reads as "this
//! does not matter" when it only means "this cannot matter here".
//!
//! Some parameters act only through others. The wind moves nothing by itself: it enters the
//! physics only as the air velocity in the airframe's drag and the rocket's drag
//! (dynamics/rigid_body.rs, dynamics/rocket_flight.rs), so in a world where both drags are
//! zero (the paper's, params/paper-exact.toml) no wind parameter can change a row.

use crate::params::{Key, PARAMS, ParamSet};
use crate::sim::scenario::{Scenario, SweepSpec};

/// Parameters that act only while one of `through` is non-zero.
struct ActsThrough {
    /// The file-key prefix of the group (`wind.`).
    group: &'static str,
    through: &'static [Key],
    /// What the world lacks when every one of `through` is zero.
    lacks: &'static str,
    fix: &'static str,
}

const RULES: [ActsThrough; 1] = [ActsThrough {
    group: "wind.",
    through: &[
        Key::AIRFRAME_DRAG_COEFFICIENT_NS2PM2,
        Key::ROCKET_DRAG_PER_MASS,
    ],
    lacks: "no drag on the airframe or the rocket, and wind acts only through drag",
    fix: "fly a scenario whose world has drag (paper-wind), or add drag with --params \
          (airframe.drag_coefficient_ns2pm2, rocket.drag_per_mass)",
}];

/// Refuses a spec varying a parameter that cannot act in `scenario` flown on `base`: the
/// parameters it acts through are zero in `base`, are not varied, and no scheduled event of
/// the scenario sets them. The reason names the parameter, the zeros and their files.
pub fn check_can_act(scenario: &Scenario, base: &ParamSet, spec: &SweepSpec) -> Result<(), String> {
    let set_by_event = |key: Key| {
        scenario.events.iter().any(|e| {
            e.changes()
                .unwrap_or_default()
                .iter()
                .any(|&(i, v)| i == key.index() && v != 0.0)
        })
    };
    for vary in &spec.vary {
        let Some(rule) = RULES
            .iter()
            .find(|r| PARAMS[vary.index].key.name().starts_with(r.group))
        else {
            continue;
        };
        let acts = rule
            .through
            .iter()
            .any(|&k| base.get(k) != 0.0 || spec.varies(k.index()) || set_by_event(k));
        if acts {
            continue;
        }
        let zeros: Vec<String> = rule
            .through
            .iter()
            .map(|&k| format!("{} = 0 from {}", k.def().mav_name, base.origin(k).display()))
            .collect();
        return Err(format!(
            "--vary {}: {} cannot act in scenario {}: its world has {} ({}); {}",
            vary.text(),
            vary.name,
            scenario.name,
            rule.lacks,
            zeros.join(", "),
            rule.fix
        ));
    }
    Ok(())
}
