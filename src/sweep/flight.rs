//! One run of a sweep: draw, fly headless, score → one [`Row`].

use std::io::Write;
use std::path::Path;

use nalgebra::Vector3;

use crate::dynamics::Facade;
use crate::params::{Key, ParamSet, resolve};
use crate::sim::FlightLog;
use crate::sim::scenario::{Scenario, Summary, run};

use super::draw::{draws, run_seed};
use super::row::{Row, q, q_opt};
use crate::sim::scenario::SweepSpec;

/// A `not_fired` row's reason when the run could not fly at all (the why is in `error`).
const COULD_NOT_FLY: &str = "the run could not fly (see error)";

/// A scenario made ready for a sweep: the spec checked against its parameters, and its
/// events adjusted so that the draws hold from the start of every flight.
#[derive(Clone, Debug)]
pub struct Prepared {
    scenario: Scenario,
    base: ParamSet,
    spec: SweepSpec,
    facade: Option<Facade>,
    seed_index: usize,
    /// What the user should know before trusting the numbers (events that override a draw).
    pub notes: Vec<String>,
}

impl Prepared {
    /// `base` is the scenario's parameter set (its files and any overlays). A varied parameter
    /// takes its drawn value from the start of the flight: it is set in the parameters the
    /// flight starts with and replaces what the scenario's own events at 0 s would set (as
    /// does each run's SIM_SEED); the scenario's later events still apply, with a note.
    /// Refuses draws the vehicle would not accept ([`SweepSpec::check_flyable`]) and varied
    /// parameters that cannot act in the scenario's world ([`super::inert`]).
    pub fn new(scenario: &Scenario, base: ParamSet, spec: SweepSpec) -> Result<Self, String> {
        spec.check_flyable(&base)?;
        super::inert::check_can_act(scenario, &base, &spec)?;
        let seed_index = Key::SENSORS_SEED.index();
        let mut scenario = scenario.clone();
        let mut notes = Vec::new();
        let overridden = |name: &str| {
            resolve(name).is_some_and(|(i, _)| {
                i == seed_index
                    || spec.varies(i)
                    || crate::params::linked(i, 0.0).is_some_and(|(j, _)| j == seed_index)
            })
        };
        for e in &mut scenario.events {
            if e.at_s == 0.0 {
                e.set.retain(|name, _| !overridden(name));
            } else {
                for name in e.set.keys().filter(|n| overridden(n)) {
                    notes.push(format!(
                        "the scenario's event at {} s sets {name}: from then on it replaces the \
                         drawn value",
                        e.at_s
                    ));
                }
            }
        }
        Ok(Self {
            facade: scenario.facade(),
            scenario,
            base,
            spec,
            seed_index,
            notes,
        })
    }

    pub fn spec(&self) -> &SweepSpec {
        &self.spec
    }

    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The varied parameters' names as given (runs.csv's columns).
    pub fn names(&self) -> Vec<String> {
        self.spec.vary.iter().map(|v| v.name.clone()).collect()
    }

    /// Flies run `run_index`. Never fails: a run that cannot fly is a row saying why.
    pub fn fly(&self, run_index: u64) -> Row {
        self.fly_logged(run_index, None::<&mut FlightLog<std::io::Sink>>)
    }

    /// Flies run `run_index` as [`Prepared::fly`] does, writing its flight log to `log` (`sweep
    /// --run I`). The log is only written: the row is the same with it or without.
    pub fn fly_logged<W: Write>(&self, run_index: u64, log: Option<&mut FlightLog<W>>) -> Row {
        let seed = run_seed(self.spec.seed, run_index);
        let values = draws(&self.spec, run_index);
        let mut row = Row::new(run_index, seed, values.clone());
        let origin = Path::new("<sweep draw>");
        let mut params = self.base.clone();
        let set = params
            .set(self.seed_index, f64::from(seed), origin)
            .and_then(|()| {
                self.spec
                    .vary
                    .iter()
                    .zip(&values)
                    .try_for_each(|(vary, v)| {
                        params
                            .set(vary.index, v * vary.to_file, origin)
                            .map_err(|e| format!("{} = {v}: {e}", vary.name))
                    })
            });
        if let Err(e) = set {
            row.error = e;
            row.not_fired_reason = COULD_NOT_FLY.into();
            return row;
        }
        let flown = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            run(&self.scenario, &params, log)
        }));
        match flown {
            Ok(Ok(summary)) => self.score(&mut row, &summary),
            Ok(Err(e)) => row.error = e.to_string(),
            Err(panic) => {
                let what = panic
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                row.error = format!("the simulation panicked: {what}");
            }
        }
        if !row.error.is_empty() {
            row.not_fired_reason = COULD_NOT_FLY.into();
        }
        row
    }

    fn score(&self, row: &mut Row, summary: &Summary) {
        row.crashed = summary.crashed;
        row.not_fired_reason = summary.not_fired.clone().unwrap_or_default();
        row.completed = summary.completed;
        row.sim_s = q(summary.duration_s);
        let Some(l) = &summary.launch else {
            return;
        };
        row.result = l.impact.outcome.into();
        row.miss_m = q_opt(l.impact.miss_distance);
        if let (Some(_), Some(f)) = (l.impact.miss_distance, self.facade) {
            let off = l.impact.point - f.window_centre;
            let facing = -f.normal;
            let right = Vector3::z().cross(&facing); // NED: down × facing is the viewer's right
            row.impact_right_m = q_opt(Some(off.dot(&right)));
            row.impact_up_m = q_opt(Some(-off.z));
        }
        row.hold_error_m = q_opt(Some(l.hold_error_m));
        row.tilt_deg = q_opt(Some(l.tilt_deg));
        row.altitude_excursion_m = q_opt(Some(l.altitude_excursion_m));
        row.pitch_transient_deg = q_opt(Some(l.pitch_transient_deg));
        row.recovered_s = q_opt(Some(l.recovered_s));
        row.launch_s = q_opt(Some(l.time_s));
    }
}
