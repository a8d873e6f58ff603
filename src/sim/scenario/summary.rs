//! What a run measured, and its report.

use crate::dynamics::Impact;

/// Duration of one step of the run.
#[derive(Clone, Debug, PartialEq)]
pub struct StepReport {
    pub label: String,
    pub start_s: f64,
    pub end_s: Option<f64>,
}

/// What the run measured. Distances in m, angles in degrees, times in s of simulated time.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub name: String,
    pub completed: bool,
    pub duration_s: f64,
    pub launch_point_reached_s: Option<f64>,
    pub overshoot_m: Option<f64>,
    pub hold_error_m: Option<f64>,
    pub yaw_turn_s: Vec<f64>,
    pub max_tilt_deg: f64,
    pub max_abs_roll_deg: f64,
    pub max_abs_pitch_deg: f64,
    pub touchdown_speed_mps: Option<f64>,
    pub launch: Option<LaunchReport>,
    pub steps: Vec<StepReport>,
    /// The vehicle came down tilted and lies where it fell; the run ended there.
    pub crashed: bool,
    /// Why no rocket left (None when one did), e.g. "no steady moment in 183.0 s at the fire
    /// step (…): at best tilted 11.2 deg (LNCH_MAX_TILT 10.0)".
    pub not_fired: Option<String>,
}

/// What the launch did to the vehicle and where the rocket went.
#[derive(Clone, Debug, PartialEq)]
pub struct LaunchReport {
    pub time_s: f64,
    pub impact: Impact,
    /// Distance from the hold point when the rocket left (true position), m.
    pub hold_error_m: f64,
    /// Tilt when the rocket left (true attitude), degrees.
    pub tilt_deg: f64,
    /// Largest altitude error from the hold point after the launch, m.
    pub altitude_excursion_m: f64,
    /// Largest |pitch| after the launch (paper frame), degrees.
    pub pitch_transient_deg: f64,
    /// Time after the launch when the vehicle was last more than 0.1 m from the hold point, s.
    pub recovered_s: f64,
}

impl Summary {
    /// Human-readable report, one figure per line.
    pub fn render(&self) -> String {
        let opt =
            |v: Option<f64>, unit: &str| v.map_or("n/a".to_string(), |x| format!("{x:.3} {unit}"));
        let mut s = String::new();
        s += &format!(
            "scenario {}: {}\n",
            self.name,
            if self.completed {
                "completed"
            } else if self.crashed {
                "NOT completed (crashed)"
            } else {
                "NOT completed (time limit)"
            }
        );
        s += &format!("  simulated time          {:.2} s\n", self.duration_s);
        s += &format!(
            "  launch point reached at {}\n",
            opt(self.launch_point_reached_s, "s")
        );
        s += &format!("  overshoot               {}\n", opt(self.overshoot_m, "m"));
        s += &format!(
            "  hold error (max)        {}\n",
            opt(self.hold_error_m, "m")
        );
        for t in &self.yaw_turn_s {
            s += &format!("  yaw turn                {t:.2} s\n");
        }
        s += &format!(
            "  max tilt                {:.2} deg (|roll| ≤ {:.2}, |pitch| ≤ {:.2})\n",
            self.max_tilt_deg, self.max_abs_roll_deg, self.max_abs_pitch_deg
        );
        s += &format!(
            "  touchdown speed         {}\n",
            opt(self.touchdown_speed_mps, "m/s")
        );
        if let Some(l) = &self.launch {
            let outcome = l.impact.outcome.phrase();
            s += &format!("  launch at               {:.2} s\n", l.time_s);
            s += &format!(
                "  rocket                  {outcome}, {} from the window centre, after {:.3} s\n",
                opt(l.impact.miss_distance, "m"),
                l.impact.time
            );
            s += &format!(
                "  launch transient        altitude {:.3} m, pitch {:.2} deg, within 0.1 m after {:.2} s\n",
                l.altitude_excursion_m, l.pitch_transient_deg, l.recovered_s
            );
        }
        if let Some(why) = &self.not_fired {
            s += &format!("  not fired               {why}\n");
        }
        s += "  steps:\n";
        for r in &self.steps {
            let end = r.end_s.map_or("—".to_string(), |e| format!("{e:.2}"));
            s += &format!("    {:>8.2} → {:>8} s  {}\n", r.start_s, end, r.label);
        }
        s
    }
}
