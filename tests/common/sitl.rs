//! The binary as a child process, and free loopback ports, for the socket tests.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Child, Command, Stdio};

/// Kills the simulator when dropped, so a failing test leaves no process behind.
pub struct Sitl(pub Child);

impl Drop for Sitl {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A loopback port that was free a moment ago (for TCP; UDP ports come from the same range).
pub fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// `firedrone-sitl run` with the repository's parameters in the paper's world (no drag, the
/// true state: `params/paper-exact.toml`, so that holds are exact), state in `state`, output
/// discarded; the caller adds the links and options.
pub fn run_command(state: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_firedrone-sitl"));
    c.arg("run")
        .arg("--base-params")
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/params/firedrone.toml"
        ))
        .arg("--params")
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/params/paper-exact.toml"
        ))
        .arg("--state-dir")
        .arg(state)
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    c
}
