//! A scenario's checks: every value finite and in range, every step possible with what the
//! scenario gives (a `fire` needs a target, a window and a launch point), the `[sweep]` table's
//! words (`SweepSpec`).

use super::file::{Scenario, Step};
use super::sweep_spec::SweepSpec;

impl Scenario {
    pub(super) fn check(&self) -> Result<(), String> {
        let finite = |key: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(format!("key `{key}` = {v}: must be finite"))
            }
        };
        if self.params.is_empty() {
            return Err("key `params` = []: needs at least the base parameter file".into());
        }
        if let Some(sweep) = &self.sweep {
            SweepSpec::from_table(sweep).map_err(|m| format!("key `sweep`: {m}"))?;
        }
        for (i, e) in self.events.iter().enumerate() {
            if !(e.at_s.is_finite() && e.at_s >= 0.0) {
                return Err(format!(
                    "key `events[{i}].at_s` = {}: must be ≥ 0 s",
                    e.at_s
                ));
            }
            e.changes()
                .map_err(|m| format!("key `events[{i}].set`: {m}"))?;
        }
        if !(self.max_duration_s > 0.0 && self.max_duration_s <= 86_400.0) {
            return Err(format!(
                "key `max_duration_s` = {}: must be in (0, 86400] s",
                self.max_duration_s
            ));
        }
        let s = &self.start;
        for (k, v) in [
            ("start.x_m", s.x_m),
            ("start.y_m", s.y_m),
            ("start.z_m", s.z_m),
            ("start.yaw_deg", s.yaw_deg),
        ] {
            finite(k, v)?;
        }
        if s.z_m < 0.0 {
            return Err(format!(
                "key `start.z_m` = {}: the ground is at z = 0",
                s.z_m
            ));
        }
        if let Some(w) = self.window
            && !(w.width_m > 0.0
                && w.height_m > 0.0
                && w.width_m.is_finite()
                && w.height_m.is_finite())
        {
            return Err(format!(
                "key `window` = {} × {} m: both must be > 0",
                w.width_m, w.height_m
            ));
        }
        for (name, p) in [("target", self.target), ("launch_point", self.launch_point)] {
            if let Some(p) = p {
                for (axis, v) in [("x_m", p.x_m), ("y_m", p.y_m), ("z_m", p.z_m)] {
                    finite(&format!("{name}.{axis}"), v)?;
                }
            }
        }
        for (i, step) in self.steps.iter().enumerate() {
            let key = |k: &str| format!("steps[{i}].{k}");
            match *step {
                Step::Goto {
                    x_m,
                    y_m,
                    z_m,
                    yaw_deg,
                    tolerance_m,
                } => {
                    for (k, v) in [
                        ("x_m", x_m),
                        ("y_m", y_m),
                        ("z_m", z_m),
                        ("yaw_deg", yaw_deg.unwrap_or(0.0)),
                    ] {
                        finite(&key(k), v)?;
                    }
                    if !(tolerance_m > 0.0 && tolerance_m.is_finite()) {
                        return Err(format!(
                            "key `{}` = {tolerance_m}: must be > 0",
                            key("tolerance_m")
                        ));
                    }
                }
                Step::Hold { seconds } if !(seconds >= 0.0 && seconds.is_finite()) => {
                    return Err(format!("key `{}` = {seconds}: must be ≥ 0", key("seconds")));
                }
                Step::Fire
                    if self.target.is_none()
                        || self.window.is_none()
                        || self.launch_point.is_none() =>
                {
                    return Err(format!(
                        "key `{}` = \"fire\": the scenario needs a [target], a [window] and a [launch_point]",
                        key("do")
                    ));
                }
                Step::FaceTarget { .. } if self.target.is_none() => {
                    return Err(format!(
                        "key `{}` = \"face_target\": the scenario has no [target]",
                        key("do")
                    ));
                }
                Step::FaceTarget { tolerance_deg } | Step::Yaw { tolerance_deg, .. }
                    if !(tolerance_deg > 0.0 && tolerance_deg.is_finite()) =>
                {
                    return Err(format!(
                        "key `{}` = {tolerance_deg}: must be > 0",
                        key("tolerance_deg")
                    ));
                }
                Step::Yaw { yaw_deg, .. } => finite(&key("yaw_deg"), yaw_deg)?,
                _ => {}
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::file::{Scenario, ScheduledEvent, Step, SweepTable};

    /// A scenario that passes every check: a site, and arm, go, face, fire, land.
    fn good() -> Scenario {
        let steps = vec![
            Step::Arm,
            Step::Goto {
                x_m: 0.0,
                y_m: 0.0,
                z_m: 6.0,
                yaw_deg: None,
                tolerance_m: 0.3,
            },
            Step::FaceTarget { tolerance_deg: 1.0 },
            Step::Fire,
            Step::Land,
        ];
        Scenario::for_tests(steps, 60.0)
    }

    /// A change to `good()`.
    type Edit = fn(&mut Scenario);

    /// The check's message for `good()` changed by `edit`.
    fn refused(edit: impl FnOnce(&mut Scenario)) -> String {
        let mut s = good();
        edit(&mut s);
        s.check().expect_err("refused")
    }

    fn set(toml_text: &str) -> toml::Table {
        toml::from_str(toml_text).unwrap()
    }

    #[test]
    fn a_good_scenario_passes() {
        assert_eq!(good().check(), Ok(()));
    }

    #[test]
    fn each_value_out_of_range_is_named_by_its_key() {
        let cases: [(Edit, &str); 10] = [
            (|s| s.params.clear(), "key `params` = []"),
            (|s| s.max_duration_s = 0.0, "key `max_duration_s` = 0"),
            (
                |s| s.max_duration_s = 86_401.0,
                "key `max_duration_s` = 86401",
            ),
            (
                |s| s.max_duration_s = f64::NAN,
                "key `max_duration_s` = NaN",
            ),
            (|s| s.start.x_m = f64::INFINITY, "key `start.x_m` = inf"),
            (|s| s.start.yaw_deg = f64::NAN, "key `start.yaw_deg`"),
            (
                |s| s.start.z_m = -1.0,
                "key `start.z_m` = -1: the ground is at z = 0",
            ),
            (
                |s| s.window.as_mut().unwrap().height_m = 0.0,
                "key `window` = 1.2 × 0 m",
            ),
            (
                |s| s.target.as_mut().unwrap().y_m = f64::NAN,
                "key `target.y_m` = NaN",
            ),
            (
                |s| s.launch_point.as_mut().unwrap().z_m = f64::NEG_INFINITY,
                "key `launch_point.z_m` = -inf",
            ),
        ];
        for (edit, want) in cases {
            let err = refused(edit);
            assert!(err.contains(want), "{err} (wanted {want})");
        }
    }

    #[test]
    fn events_are_checked_by_time_and_by_parameter() {
        let event = |at_s, text: &str| ScheduledEvent {
            at_s,
            set: set(text),
        };
        let ok = |s: &mut Scenario| s.events.push(event(1.0, "SIM_WIND_SPD = 4"));
        let mut s = good();
        ok(&mut s);
        assert_eq!(s.check(), Ok(()));
        for (e, want) in [
            (event(-1.0, "SIM_WIND_SPD = 4"), "key `events[1].at_s` = -1"),
            (event(f64::NAN, "SIM_WIND_SPD = 4"), "key `events[1].at_s`"),
            (event(2.0, "NO_SUCH = 1"), "key `events[1].set`: `NO_SUCH`"),
            (event(2.0, "SIM_WIND_SPD = -3"), "`SIM_WIND_SPD` = -3"),
            (event(2.0, "SIM_WIND_SPD = \"fast\""), "not a number"),
        ] {
            let err = refused(|s| {
                ok(s);
                s.events.push(e);
            });
            assert!(err.contains(want), "{err} (wanted {want})");
        }
    }

    #[test]
    fn each_step_is_checked_with_its_index() {
        let goto = |z_m, tolerance_m| Step::Goto {
            x_m: 0.0,
            y_m: 0.0,
            z_m,
            yaw_deg: Some(90.0),
            tolerance_m,
        };
        for (step, want) in [
            (goto(f64::NAN, 0.3), "key `steps[5].z_m` = NaN"),
            (
                goto(5.0, 0.0),
                "key `steps[5].tolerance_m` = 0: must be > 0",
            ),
            (
                Step::Hold { seconds: -1.0 },
                "key `steps[5].seconds` = -1: must be ≥ 0",
            ),
            (
                Step::Yaw {
                    yaw_deg: f64::INFINITY,
                    tolerance_deg: 1.0,
                },
                "key `steps[5].yaw_deg` = inf",
            ),
            (
                Step::Yaw {
                    yaw_deg: 10.0,
                    tolerance_deg: 0.0,
                },
                "key `steps[5].tolerance_deg` = 0",
            ),
            (
                Step::FaceTarget {
                    tolerance_deg: -1.0,
                },
                "key `steps[5].tolerance_deg` = -1",
            ),
        ] {
            let err = refused(|s| s.steps.push(step));
            assert!(err.contains(want), "{err} (wanted {want})");
        }
    }

    #[test]
    fn fire_and_face_target_need_the_site() {
        let err = refused(|s| s.window = None);
        assert!(
            err.contains("key `steps[3].do` = \"fire\": the scenario needs a [target]"),
            "{err}"
        );
        let err = refused(|s| {
            s.target = None;
            s.steps.retain(|st| *st != Step::Fire);
        });
        assert!(
            err.contains("key `steps[2].do` = \"face_target\": the scenario has no [target]"),
            "{err}"
        );
    }

    #[test]
    fn a_bad_sweep_table_is_refused_at_load() {
        let mut s = good();
        s.sweep = Some(SweepTable {
            runs: Some(3),
            seed: None,
            vary: vec!["NOT_A_PARAMETER=uniform:0:1".into()],
        });
        let err = s.check().unwrap_err();
        assert!(
            err.starts_with("key `sweep`: --vary NOT_A_PARAMETER=uniform:0:1: unknown parameter"),
            "{err}"
        );
        s.sweep = Some(SweepTable {
            runs: Some(3),
            seed: None,
            vary: vec!["SIM_WIND_SPD=uniform:0:8".into()],
        });
        assert_eq!(s.check(), Ok(()));
    }
}
