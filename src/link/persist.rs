//! What the vehicle keeps across runs, in the state folder: the signing key and timestamp
//! (mode 0600), the parameter overlay, the mission. Restored before any link is up (and what
//! was restored told to the start-up banner); whatever changed is written after each turn,
//! atomically. A write that fails leaves the change in force and tells the GCS why, at most
//! once a minute.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::files::{write_atomically, write_private};
use crate::mavlink::MavlinkVehicle;
use crate::sim::SimVehicle;
use crate::vehicle::Severity;

use super::RunOptions;

/// A failed save is told to the GCS at most this often (wall clock): a GCS setting parameters
/// in a loop gets one warning a minute, not one a change.
pub const SAVE_WARNING_EVERY: Duration = Duration::from_secs(60);

/// Where the signing key in force came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum KeyOrigin {
    /// Stored in the state folder by an earlier run.
    Stored(PathBuf),
    /// `--signing-key` (stored in the state folder for later runs).
    CommandLine,
}

/// What `restore` found in the state folder.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Restored {
    /// The signing key in force at the start, if any.
    pub signing: Option<KeyOrigin>,
    /// A stored mission: its item count, or why it was not restored. None: none stored.
    pub mission: Option<Result<usize, String>>,
}

/// The stored signing key, then `--signing-key` over it, then the stored mission.
pub(super) fn restore(
    options: &RunOptions,
    core: &mut MavlinkVehicle,
    vehicle: &mut SimVehicle,
) -> std::io::Result<Restored> {
    let mut restored = Restored::default();
    if let Some(file) = &options.signing_file
        && file.exists()
    {
        // A key from an earlier run: a file that cannot be read stops the start, since running
        // unsigned would silently open the vehicle.
        let text = std::fs::read_to_string(file)
            .map_err(|e| std::io::Error::other(format!("{}: cannot read: {e}", file.display())))?;
        core.restore_signing(&text)
            .map_err(|e| std::io::Error::other(format!("{}: {e}", file.display())))?;
        tracing::info!("{}: signing key restored", file.display());
        restored.signing = Some(KeyOrigin::Stored(file.clone()));
    }
    if let Some(key) = options.signing_key {
        core.provision_key(key);
        restored.signing = Some(KeyOrigin::CommandLine);
    }
    if !core.signing_keyed() {
        // A stored zero key (signing turned off) is no key.
        restored.signing = None;
    }
    if let Some(file) = vehicle.mission_file()
        && file.exists()
    {
        // A mission from an earlier run; one that cannot be read is reported and ignored.
        let result = std::fs::read_to_string(&file)
            .map_err(|e| e.to_string())
            .and_then(|text| core.restore_mission(&text, vehicle));
        match &result {
            Ok(n) => tracing::info!("{}: mission of {n} items restored", file.display()),
            Err(e) => tracing::warn!("{}: mission not restored: {e}", file.display()),
        }
        restored.mission = Some(result);
    }
    Ok(restored)
}

/// When the GCS was last told of a save that failed.
#[derive(Debug, Default)]
pub(super) struct FailedSaves {
    last_told: Option<Instant>,
}

impl FailedSaves {
    /// Logs every failure; tells the GCS (a STATUSTEXT warning naming the file and the reason)
    /// if it has not been told in the last `SAVE_WARNING_EVERY`.
    fn report(
        &mut self,
        what: &str,
        file: &Path,
        e: &std::io::Error,
        now: Instant,
        vehicle: &mut SimVehicle,
    ) {
        tracing::warn!("{}: cannot save {what}: {e}", file.display());
        if self
            .last_told
            .is_some_and(|t| now.saturating_duration_since(t) < SAVE_WARNING_EVERY)
        {
            return;
        }
        self.last_told = Some(now);
        vehicle.autopilot_mut().notify(
            Severity::Warning,
            format!(
                "Not saved ({what}; in force until restart): {}: {e}",
                file.display()
            ),
        );
    }
}

/// Writes what changed since the last turn. A write that fails is reported; the vehicle flies on
/// with the change in force.
pub(super) fn save(
    options: &RunOptions,
    core: &mut MavlinkVehicle,
    vehicle: &mut SimVehicle,
    failed: &mut FailedSaves,
    now: Instant,
) {
    if let Some(stored) = core.take_signing_to_persist()
        && let Some(file) = &options.signing_file
    {
        let result = match stored {
            Some(text) => write_private(file, &text),
            None if file.exists() => std::fs::remove_file(file),
            None => Ok(()),
        };
        if let Err(e) = result {
            failed.report("signing key", file, &e, now, vehicle);
        }
    }
    if let Some((file, text)) = vehicle.take_param_overlay()
        && let Err(e) = write_atomically(&file, &text)
    {
        failed.report("parameters", &file, &e, now, vehicle);
    }
    if let Some(text) = core.take_mission_to_persist()
        && let Some(file) = vehicle.mission_file()
        && let Err(e) = write_atomically(&file, &text)
    {
        failed.report("mission", &file, &e, now, vehicle);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Key;
    use crate::vehicle::Event;

    /// A vehicle whose state folder is a regular file: nothing can be written under it.
    fn unsavable() -> (tempfile::TempDir, SimVehicle, RunOptions) {
        let dir = tempfile::tempdir().unwrap();
        let blocked = dir.path().join("not-a-folder");
        std::fs::write(&blocked, "").unwrap();
        let vehicle = SimVehicle::new(
            vec![PathBuf::from(crate::builtin::DEFAULT_PARAMS)],
            Some(blocked.join("params.toml")),
            crate::vehicle::GeoPoint {
                lat_deg: -35.0,
                lon_deg: 149.0,
                alt_m: 584.0,
            },
            0.0,
        )
        .unwrap();
        let options = RunOptions {
            outs: Vec::new(),
            listens: Vec::new(),
            unix_epoch_us: 0,
            signing_key: None,
            accept_unsigned: Vec::new(),
            signing_file: Some(blocked.join("signing.toml")),
            logs_dir: None,
            photos_dir: None,
            stop: Default::default(),
            exit_at_end: false,
            video: Default::default(),
        };
        (dir, vehicle, options)
    }

    fn warnings(vehicle: &mut SimVehicle) -> Vec<String> {
        vehicle
            .autopilot_mut()
            .take_events()
            .into_iter()
            .filter(|e: &Event| e.severity == Severity::Warning)
            .map(|e| e.text)
            .collect()
    }

    #[test]
    fn a_parameter_that_cannot_be_saved_applies_and_the_gcs_hears_why_once_a_minute() {
        let (_dir, mut vehicle, options) = unsavable();
        let mut core = MavlinkVehicle::new(0);
        let mut failed = FailedSaves::default();
        let t0 = Instant::now();
        let mut set_and_save = |vehicle: &mut SimVehicle, wind: f64, after_s: u64| {
            vehicle
                .set_param(Key::WIND_SPEED_MPS.index(), wind)
                .unwrap();
            let now = t0 + Duration::from_secs(after_s);
            save(&options, &mut core, vehicle, &mut failed, now);
            warnings(vehicle)
        };
        let first = set_and_save(&mut vehicle, 3.0, 0);
        assert_eq!(first.len(), 1, "{first:?}");
        assert!(
            first[0].starts_with("Not saved (parameters; in force until restart): ")
                && first[0].contains("not-a-folder/params.toml: "),
            "{}",
            first[0]
        );
        assert_eq!(vehicle.config().wind.speed, 3.0, "in force all the same");
        // Two more failures within the minute: logged, not told.
        assert!(set_and_save(&mut vehicle, 4.0, 30).is_empty());
        assert!(set_and_save(&mut vehicle, 5.0, 59).is_empty());
        assert_eq!(vehicle.config().wind.speed, 5.0);
        // A minute after the last warning: told again.
        assert_eq!(set_and_save(&mut vehicle, 6.0, 60).len(), 1);
        assert!(set_and_save(&mut vehicle, 7.0, 61).is_empty());
    }

    #[test]
    fn what_is_set_for_this_run_only_is_never_written_nor_warned_of() {
        let (_dir, mut vehicle, options) = unsavable();
        let mut core = MavlinkVehicle::new(0);
        let mut failed = FailedSaves::default();
        let speedup = Key::SIM_SPEEDUP.index();
        let wind = Key::WIND_SPEED_MPS.index();
        vehicle.set_param_unsaved(speedup, 10.0).unwrap();
        // Two instructor events on one parameter: what persists is still the value before.
        vehicle.set_param_unsaved(wind, 3.0).unwrap();
        vehicle.set_param_unsaved(wind, 5.0).unwrap();
        assert_eq!(vehicle.config().wind.speed, 5.0);
        save(
            &options,
            &mut core,
            &mut vehicle,
            &mut failed,
            Instant::now(),
        );
        assert!(warnings(&mut vehicle).is_empty());
        assert_eq!(vehicle.take_param_overlay(), None);
        // A GCS's change is the vehicle's: written with the run's own left out.
        vehicle
            .set_param(Key::LAUNCHER_ROUNDS.index(), 2.0)
            .unwrap();
        let (_, overlay) = vehicle.take_param_overlay().unwrap();
        assert!(overlay.contains("rounds = 2.0"), "{overlay}");
        assert!(
            !overlay.contains("speedup") && !overlay.contains("speed_mps"),
            "{overlay}"
        );
    }

    #[test]
    fn nothing_unsaved_nothing_said() {
        let (_dir, mut vehicle, options) = unsavable();
        let mut core = MavlinkVehicle::new(0);
        let mut failed = FailedSaves::default();
        save(
            &options,
            &mut core,
            &mut vehicle,
            &mut failed,
            Instant::now(),
        );
        assert!(warnings(&mut vehicle).is_empty());
    }
}
