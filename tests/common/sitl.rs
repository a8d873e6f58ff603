//! The binary as a child process, and free loopback ports, for the socket tests.
#![allow(dead_code)]

use std::process::Child;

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
