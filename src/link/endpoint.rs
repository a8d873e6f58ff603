//! What the command line names: an endpoint (`udp:HOST:PORT`, `tcp:HOST:PORT`) and a speedup.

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

impl std::str::FromStr for Speedup {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "max" {
            return Ok(Speedup::Max);
        }
        match s.parse::<f64>() {
            Ok(f) if f.is_finite() && f > 0.0 && f <= 100_000.0 => Ok(Speedup::Factor(f)),
            _ => Err(format!("`{s}`: a factor in (0, 100000] or `max`")),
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
            assert!(bad.parse::<Speedup>().is_err(), "{bad}");
        }
        assert_eq!(Speedup::Max.as_param(), 0.0);
        assert_eq!(Speedup::from_param(0.0), Speedup::Max);
        assert_eq!(Speedup::from_param(-3.0), Speedup::Max);
        assert_eq!(Speedup::from_param(4.0), Speedup::Factor(4.0));
        assert_eq!(Speedup::Max.expected(), 1000.0);
    }
}
