//! The cluster path run for real (issue 19): tools/slurm-array-test starts a single-node Slurm
//! (slurmctld, slurmd and munged from Debian's slurm-wlm and munge, on private ports and a
//! private socket), submits tools/cluster/slurm-sweep.sh as an array job and slurm-merge.sh as
//! a job depending on it, waits for both, and compares the merged folder byte for byte with
//! the same sweep flown on one machine.
//!
//! Skipped only where Slurm cannot start (not root, the packages missing), saying why on
//! stderr; under CI (`CI` set, as .ci/run runs, which installs the packages) that is a failure.

#[path = "support/hover_shot.rs"]
mod hover_shot;

use std::path::Path;
use std::process::Command;

/// The script's exit code for "Slurm cannot start here".
const CANNOT_START: i32 = 77;

#[test]
fn a_sharded_sweep_runs_as_a_slurm_array_and_merges_to_the_one_machine_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let file = hover_shot::scenario(tmp.path(), hover_shot::DEFAULT_WORLD, "");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/slurm-array-test");
    let out = Command::new("bash")
        .arg(&script)
        .arg(env!("CARGO_BIN_EXE_firedrone-sitl"))
        .arg(&file)
        .arg("3")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    if out.status.code() == Some(CANNOT_START) {
        let why = stderr.trim();
        assert!(
            std::env::var_os("CI").is_none(),
            "under CI the Slurm test must run: {why}"
        );
        eprintln!("\n!!!!! SKIPPED: the Slurm array test did not run: {why} !!!!!\n");
        return;
    }
    assert!(out.status.success(), "{stdout}\n{stderr}");
    assert!(
        stdout.contains("array job") && stdout.contains("(3 tasks)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("merged folder of 3 array tasks = one machine's, byte for byte"),
        "{stdout}"
    );
}
