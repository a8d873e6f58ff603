//! Who can reach the vehicle, and whether it may start so: a vehicle that carries a rocket
//! and is reachable from other hosts starts only signed, unless `--insecure` says otherwise.

/// The exposure of a vehicle about to start.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exposure {
    /// Every endpoint on loopback: only this machine reaches it.
    Local,
    /// Reachable from other hosts, and signed (a key given or stored).
    RemoteSigned,
    /// Reachable and unsigned, with `--insecure`: starts, with a warning.
    RemoteInsecure,
    /// Reachable and unsigned without `--insecure`: refused.
    RemoteUnsigned,
}

/// Why an unsigned, reachable vehicle does not start, and how to start it.
pub const REFUSAL: &str = "refusing to start: other hosts could reach this vehicle, which carries \
     a rocket, and no signing key is set. Provision one with --signing-key FILE (64 hex digits or \
     a passphrase), or from this machine with MAVProxy's `signing setup PASSPHRASE`; or pass \
     --insecure to run unsigned anyway";

/// What `--insecure` prints when it matters.
pub const INSECURE_WARNING: &str = "warning: --insecure: reachable from other hosts without \
     signing; anyone who reaches the port can arm the vehicle and fire";

impl Exposure {
    /// `remote`: an endpoint off loopback; `keyed`: signing on from the start.
    pub fn decide(remote: bool, keyed: bool, insecure: bool) -> Self {
        match (remote, keyed, insecure) {
            (false, _, _) => Exposure::Local,
            (true, true, _) => Exposure::RemoteSigned,
            (true, false, true) => Exposure::RemoteInsecure,
            (true, false, false) => Exposure::RemoteUnsigned,
        }
    }

    /// Whether it may start: the warning to print, or the refusal.
    pub fn check(self) -> Result<Option<&'static str>, &'static str> {
        match self {
            Exposure::Local | Exposure::RemoteSigned => Ok(None),
            Exposure::RemoteInsecure => Ok(Some(INSECURE_WARNING)),
            Exposure::RemoteUnsigned => Err(REFUSAL),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_reachable_unsigned_vehicle_without_insecure_is_refused() {
        for keyed in [false, true] {
            for insecure in [false, true] {
                assert_eq!(Exposure::decide(false, keyed, insecure), Exposure::Local);
                assert_eq!(Exposure::decide(false, keyed, insecure).check(), Ok(None));
            }
        }
        assert_eq!(Exposure::decide(true, true, false), Exposure::RemoteSigned);
        assert_eq!(Exposure::decide(true, true, true), Exposure::RemoteSigned);
        assert_eq!(Exposure::RemoteSigned.check(), Ok(None));
        assert_eq!(
            Exposure::decide(true, false, true),
            Exposure::RemoteInsecure
        );
        assert_eq!(Exposure::RemoteInsecure.check(), Ok(Some(INSECURE_WARNING)));
        assert_eq!(
            Exposure::decide(true, false, false),
            Exposure::RemoteUnsigned
        );
        assert_eq!(Exposure::RemoteUnsigned.check(), Err(REFUSAL));
    }

    #[test]
    fn the_refusal_says_how_to_start() {
        // The words printed since the policy began (tests/signing.rs checks some of them).
        assert_eq!(
            REFUSAL,
            "refusing to start: other hosts could reach this vehicle, which carries a rocket, and no signing key is set. Provision one with --signing-key FILE (64 hex digits or a passphrase), or from this machine with MAVProxy's `signing setup PASSPHRASE`; or pass --insecure to run unsigned anyway"
        );
        assert_eq!(
            INSECURE_WARNING,
            "warning: --insecure: reachable from other hosts without signing; anyone who reaches the port can arm the vehicle and fire"
        );
    }
}
