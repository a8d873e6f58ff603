//! What the vehicle keeps across runs, in the state folder: the signing key and timestamp
//! (mode 0600), the parameter overlay, the mission. Restored before any link is up; whatever
//! changed is written after each turn, atomically.

use crate::files::{write_atomically, write_private};
use crate::mavlink::MavlinkVehicle;
use crate::sim::SimVehicle;

use super::RunOptions;

/// The stored signing key, then `--signing-key` over it, then the stored mission.
pub(super) fn restore(
    options: &RunOptions,
    core: &mut MavlinkVehicle,
    vehicle: &mut SimVehicle,
) -> std::io::Result<()> {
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
    }
    if let Some(key) = options.signing_key {
        core.provision_key(key);
    }
    if let Some(file) = vehicle.mission_file()
        && file.exists()
    {
        // A mission from an earlier run; one that cannot be read is reported and ignored.
        match std::fs::read_to_string(&file)
            .map_err(|e| e.to_string())
            .and_then(|text| core.restore_mission(&text, vehicle))
        {
            Ok(n) => tracing::info!("{}: mission of {n} items restored", file.display()),
            Err(e) => tracing::warn!("{}: mission not restored: {e}", file.display()),
        }
    }
    Ok(())
}

/// Writes what changed since the last turn. A write that fails is reported; the vehicle flies on.
pub(super) fn save(options: &RunOptions, core: &mut MavlinkVehicle, vehicle: &mut SimVehicle) {
    if let Some(stored) = core.take_signing_to_persist()
        && let Some(file) = &options.signing_file
    {
        let result = match stored {
            Some(text) => write_private(file, &text),
            None if file.exists() => std::fs::remove_file(file),
            None => Ok(()),
        };
        if let Err(e) = result {
            tracing::warn!("{}: cannot save the signing key: {e}", file.display());
        }
    }
    if let Some((file, text)) = vehicle.take_param_overlay()
        && let Err(e) = write_atomically(&file, &text)
    {
        tracing::warn!("{}: cannot save parameters: {e}", file.display());
    }
    if let Some(text) = core.take_mission_to_persist()
        && let Some(file) = vehicle.mission_file()
        && let Err(e) = write_atomically(&file, &text)
    {
        tracing::warn!("{}: cannot save the mission: {e}", file.display());
    }
}
