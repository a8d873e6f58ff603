//! What the command line names: an endpoint (`udp:HOST:PORT`, `tcp:HOST:PORT`) and a speedup;
//! what was bound at the start (`Bound`, a line of the start-up banner each).

use std::net::SocketAddr;

/// Where to send or listen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Endpoint {
    Udp(SocketAddr),
    Tcp(SocketAddr),
}

impl Endpoint {
    /// The address, whatever the transport.
    pub fn addr(self) -> SocketAddr {
        let (Endpoint::Udp(a) | Endpoint::Tcp(a)) = self;
        a
    }
}

impl std::fmt::Display for Endpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Endpoint::Udp(a) => write!(f, "udp:{a}"),
            Endpoint::Tcp(a) => write!(f, "tcp:{a}"),
        }
    }
}

impl std::str::FromStr for Endpoint {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (kind, addr) = s
            .split_once(':')
            .ok_or_else(|| format!("`{s}`: expected udp:HOST:PORT or tcp:HOST:PORT"))?;
        let addr: SocketAddr = addr.parse().map_err(|e| format!("`{s}`: {e}"))?;
        match kind {
            "udp" => Ok(Endpoint::Udp(addr)),
            "tcp" => Ok(Endpoint::Tcp(addr)),
            _ => Err(format!("`{s}`: expected udp: or tcp:")),
        }
    }
}

/// Which way an endpoint bound at the start carries its traffic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// The vehicle sends first (`--out`, a video destination).
    SendsTo,
    /// The vehicle waits to be reached (`--listen`).
    ListensOn,
}

impl Direction {
    pub fn words(self) -> &'static str {
        match self {
            Direction::SendsTo => "sends to",
            Direction::ListensOn => "listens on",
        }
    }
}

/// An endpoint bound at the start, as the banner lists it. Every kind of endpoint (MAVLink
/// today; video, JSON physics) adds one of these where it binds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Bound {
    /// What it carries: `MAVLink`, `video`, …
    pub carries: &'static str,
    pub direction: Direction,
    /// As the command line writes it (`udp:127.0.0.1:14550`), with the port really bound.
    pub address: String,
    /// Anything a user should know about it (`unsigned accepted`), or empty.
    pub note: String,
}

/// Simulated seconds per wall second.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Speedup {
    Factor(f64),
    Max,
}

impl Speedup {
    /// SIM_SPEEDUP's value for this speedup (0 = as fast as possible).
    pub fn as_param(self) -> f64 {
        match self {
            Speedup::Factor(f) => f,
            Speedup::Max => 0.0,
        }
    }

    /// The speedup to plan telemetry with before one is measured (`max` is measured each second).
    pub(super) fn expected(self) -> f64 {
        match self {
            Speedup::Factor(f) => f,
            Speedup::Max => 1000.0,
        }
    }

    /// SIM_SPEEDUP's meaning (0 or less = as fast as possible).
    pub(super) fn from_param(x: f64) -> Self {
        if x > 0.0 {
            Speedup::Factor(x)
        } else {
            Speedup::Max
        }
    }
}

/// The largest factor (SIM_SPEEDUP's range).
const MAX_SPEEDUP: f64 = 100_000.0;
/// What `--speedup` accepts, in its refusals.
const SPEEDUP_RULE: &str = "a speedup is a factor above 0 and at most 100000 (simulated seconds \
     per wall second: 1 real time, 10 ten times faster, 0.5 half speed), or `max` (as fast as \
     the machine runs)";

impl std::str::FromStr for Speedup {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "max" {
            return Ok(Speedup::Max);
        }
        match s.parse::<f64>().ok().filter(|f| !f.is_nan()) {
            Some(f) if f > 0.0 && f <= MAX_SPEEDUP => Ok(Speedup::Factor(f)),
            Some(f) if f <= 0.0 => Err(format!("{s} is not above 0: {SPEEDUP_RULE}")),
            Some(_) => Err(format!("{s} is too large: {SPEEDUP_RULE}")),
            None => Err(format!("`{s}` is not a number: {SPEEDUP_RULE}")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoints_parse_and_print_back() {
        let e: Endpoint = "tcp:127.0.0.1:5760".parse().unwrap();
        assert_eq!(e, Endpoint::Tcp(SocketAddr::from(([127, 0, 0, 1], 5760))));
        assert_eq!(e.to_string(), "tcp:127.0.0.1:5760");
        assert_eq!(e.addr().port(), 5760);
        let u: Endpoint = "udp:0.0.0.0:14550".parse().unwrap();
        assert_eq!(u.to_string(), "udp:0.0.0.0:14550");
        assert_eq!(
            "serial:/dev/ttyS0".parse::<Endpoint>().unwrap_err(),
            "`serial:/dev/ttyS0`: invalid socket address syntax"
        );
        assert_eq!(
            "ws:127.0.0.1:1".parse::<Endpoint>().unwrap_err(),
            "`ws:127.0.0.1:1`: expected udp: or tcp:"
        );
        assert!(
            "5760"
                .parse::<Endpoint>()
                .unwrap_err()
                .contains("expected udp:HOST:PORT")
        );
    }

    #[test]
    fn speedups_parse_and_map_to_sim_speedup() {
        assert_eq!("max".parse::<Speedup>().unwrap(), Speedup::Max);
        assert_eq!("2.5".parse::<Speedup>().unwrap(), Speedup::Factor(2.5));
        for bad in ["0", "-1", "100001", "inf", "NaN", "fast"] {
            let e = bad.parse::<Speedup>().unwrap_err();
            assert!(e.ends_with(SPEEDUP_RULE), "{bad}: {e}");
        }
        // Each refusal says what is wrong with the value, then what a speedup is.
        assert!(
            "-1".parse::<Speedup>()
                .unwrap_err()
                .starts_with("-1 is not above 0: ")
        );
        assert!(
            "0".parse::<Speedup>()
                .unwrap_err()
                .starts_with("0 is not above 0: ")
        );
        assert!(
            "1e6"
                .parse::<Speedup>()
                .unwrap_err()
                .starts_with("1e6 is too large: ")
        );
        assert!(
            "fast"
                .parse::<Speedup>()
                .unwrap_err()
                .starts_with("`fast` is not a number: ")
        );
        assert_eq!(Speedup::Max.as_param(), 0.0);
        assert_eq!(Speedup::from_param(0.0), Speedup::Max);
        assert_eq!(Speedup::from_param(-3.0), Speedup::Max);
        assert_eq!(Speedup::from_param(4.0), Speedup::Factor(4.0));
        assert_eq!(Speedup::Max.expected(), 1000.0);
    }
}
