//! Every message this log writes, with ArduCopter's names, formats, labels, units and
//! multipliers where the message is ArduCopter's (AP_Logger/LogStructure.h and the libraries'
//! LogStructure.h files, ArduCopter/Log.cpp), and the UNIT and MULT tables its FMTU rows
//! refer to. LNCH and ROCK are this vehicle's own. Pure tables.
//!
//! The ids are this log's own: ArduPilot numbers its messages per build and every reader takes
//! them from the FMT rows, except FMT itself, which is always 128.

/// The two sync bytes and the message id.
pub const HEADER_LEN: usize = 3;

/// Bytes one field of format character `c` takes (0: not a format character).
pub const fn field_size(c: u8) -> usize {
    match c {
        b'b' | b'B' | b'M' => 1,
        b'h' | b'H' | b'c' | b'C' => 2,
        b'i' | b'I' | b'f' | b'e' | b'E' | b'L' | b'n' => 4,
        b'd' | b'q' | b'Q' => 8,
        b'N' => 16,
        b'Z' | b'a' => 64,
        _ => 0,
    }
}

/// One message type: what its FMT and FMTU rows say.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MessageDef {
    pub id: u8,
    /// At most 4 characters.
    pub name: &'static str,
    /// One format character per field (at most 16): b B h H i I f d n N Z c C e E L M q Q a.
    pub format: &'static str,
    /// Comma-separated field names (at most 64 characters).
    pub labels: &'static str,
    /// One UNIT id per field.
    pub units: &'static str,
    /// One MULT id per field.
    pub mults: &'static str,
}

impl MessageDef {
    /// The record's length in bytes, header included (FMT's Length).
    pub const fn record_len(&self) -> usize {
        let f = self.format.as_bytes();
        let mut n = HEADER_LEN;
        let mut i = 0;
        while i < f.len() {
            n += field_size(f[i]);
            i += 1;
        }
        n
    }
}

macro_rules! messages {
    ($($konst:ident = $id:literal, $name:literal, $fmt:literal, $labels:literal, $units:literal, $mults:literal;)*) => {
        $(pub const $konst: MessageDef = MessageDef {
            id: $id, name: $name, format: $fmt, labels: $labels, units: $units, mults: $mults,
        };)*
        /// Every message, FMT first (the order of the FMT rows at the start of a log).
        pub const MESSAGES: &[MessageDef] = &[$($konst),*];
    };
}

messages! {
    // The log's own description (AP_Logger/LogStructure.h, LOG_COMMON_STRUCTURES).
    FMT  = 128, "FMT",  "BBnNZ", "Type,Length,Name,Format,Columns", "-b---", "-----";
    UNIT = 129, "UNIT", "QbZ", "TimeUS,Id,Label", "s--", "F--";
    FMTU = 130, "FMTU", "QBNN", "TimeUS,FmtType,UnitIds,MultIds", "s---", "F---";
    MULT = 131, "MULT", "Qbd", "TimeUS,Id,Mult", "s--", "F--";
    PARM = 132, "PARM", "QNff", "TimeUS,Name,Value,Default", "s---", "F---";
    // Events, as they happen.
    MSG  = 133, "MSG",  "QZ", "TimeUS,Message", "s-", "F-";
    MODE = 134, "MODE", "QMBB", "TimeUS,Mode,ModeNum,Rsn", "s---", "F---";
    EV   = 135, "EV",   "QB", "TimeUS,Id", "s-", "F-";
    ERR  = 136, "ERR",  "QBB", "TimeUS,Subsys,ECode", "s--", "F--";
    CMD  = 137, "CMD",  "QHHHffffLLfB", "TimeUS,CTot,CNum,CId,Prm1,Prm2,Prm3,Prm4,Lat,Lng,Alt,Frame", "s-------DUm-", "F-------GG0-";
    // Attitude and the controllers (AP_AHRS, AC_AttitudeControl, ArduCopter/Log.cpp).
    ATT  = 138, "ATT",  "QffffffB", "TimeUS,DesRoll,Roll,DesPitch,Pitch,DesYaw,Yaw,AEKF", "sddddhh-", "F000000-";
    ANG  = 139, "ANG",  "Qfffffff", "TimeUS,DesRoll,Roll,DesPitch,Pitch,DesYaw,Yaw,Dt", "sddddhhs", "F0000000";
    RATE = 140, "RATE", "Qfffffffffffff", "TimeUS,RDes,R,ROut,PDes,P,POut,YDes,Y,YOut,ADes,A,AOut,AOutSlew", "skk-kk-kk-oo--", "F?????????BB--";
    CTUN = 141, "CTUN", "Qffffffefffhh", "TimeUS,ThI,ABst,ThO,ThH,DAlt,Alt,BAlt,DSAlt,SAlt,TAlt,DCRt,CRt", "s----mmmmmmnn", "F----00B000BB";
    PSCN = 142, "PSCN", "Qfffffffff", "TimeUS,DPN,TPN,PN,DVN,TVN,VN,DAN,TAN,AN", "smmmnnnooo", "F000000000";
    PSCE = 143, "PSCE", "Qfffffffff", "TimeUS,DPE,TPE,PE,DVE,TVE,VE,DAE,TAE,AE", "smmmnnnooo", "F000000000";
    PSCD = 144, "PSCD", "Qfffffffff", "TimeUS,DPD,TPD,PD,DVD,TVD,VD,DAD,TAD,AD", "smmmnnnooo", "F000000000";
    // Sensors (AP_GPS, AP_InertialSensor, AP_Baro, AP_Compass).
    GPS  = 145, "GPS",  "QBBIHBcLLeffffB", "TimeUS,I,Status,GMS,GWk,NSats,HDop,Lat,Lng,Alt,Spd,GCrs,VZ,Yaw,U", "s#-s-S-DUmnhnh-", "F--C-0BGGB000--";
    IMU  = 146, "IMU",  "QBffffffIIfBBHH", "TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,EG,EA,T,GH,AH,GHz,AHz", "s#EEEooo--O--zz", "F-000000-----00";
    BARO = 147, "BARO", "QBffcfIffB", "TimeUS,I,Alt,Press,Temp,CRt,SMS,Offset,GndTemp,Health", "s#mPOnsmO-", "F-00B0C?0-";
    MAG  = 148, "MAG",  "QBhhhhhhhhhBI", "TimeUS,I,MagX,MagY,MagZ,OfsX,OfsY,OfsZ,MOX,MOY,MOZ,Health,S", "s#GGGGGGGGG-s", "F-CCCCCCCCC-F";
    // Radio, outputs, battery (AP_Logger, AP_BattMonitor).
    RCIN = 149, "RCIN", "QHHHHHHHHHHHHHH", "TimeUS,C1,C2,C3,C4,C5,C6,C7,C8,C9,C10,C11,C12,C13,C14", "sYYYYYYYYYYYYYY", "F--------------";
    RCOU = 150, "RCOU", "QHHHHHHHHHHHHHH", "TimeUS,C1,C2,C3,C4,C5,C6,C7,C8,C9,C10,C11,C12,C13,C14", "sYYYYYYYYYYYYYY", "F--------------";
    BAT  = 151, "BAT",  "QBfffffcf", "TimeUS,Inst,Volt,VoltR,Curr,CurrTot,EnrgTot,Temp,Res", "s#vvAiJOw", "F-000!/?0";
    // The estimator (AP_NavEKF3, core 0) and the truth (SITL's SIMSTATE).
    XKF1 = 152, "XKF1", "QBccCfffffffccce", "TimeUS,C,Roll,Pitch,Yaw,VN,VE,VD,dPD,PN,PE,PD,GX,GY,GZ,OH", "s#ddhnnnnmmmkkkm", "F-BBB0000000BBBB";
    SIM  = 153, "SIM",  "QccCfLLffff", "TimeUS,Roll,Pitch,Yaw,Alt,Lat,Lng,Q1,Q2,Q3,Q4", "sddhmDU????", "FBBB0GG????";
    // This vehicle's own: a launch (mass and inertia before and after, the vehicle's tilt and
    // speed, the shot's miss distance and outcome) and the rocket's flight, NED from home.
    LNCH = 160, "LNCH", "QBfffffffffffB", "TimeUS,Rnd,M0,M1,Ix0,Iy0,Iz0,Ix1,Iy1,Iz1,Tilt,Spd,Miss,Out", "s#KKRRRRRRdnm-", "F-000000000000";
    ROCK = 161, "ROCK", "QBffffff", "TimeUS,Rnd,PN,PE,PD,VN,VE,VD", "s#mmmnnn", "F-000000";
}

/// UNIT rows: ArduPilot's `log_Units`, and `K`/`R` for LNCH's mass and inertia.
pub const UNITS: &[(char, &str)] = &[
    ('-', ""),
    ('?', "UNKNOWN"),
    ('A', "A"),
    ('a', "Ah"),
    ('d', "deg"),
    ('b', "B"),
    ('k', "deg/s"),
    ('D', "deglatitude"),
    ('e', "deg/s/s"),
    ('E', "rad/s"),
    ('G', "Gauss"),
    ('h', "degheading"),
    ('i', "A.s"),
    ('J', "W.s"),
    ('l', "l"),
    ('L', "rad/s/s"),
    ('m', "m"),
    ('n', "m/s"),
    ('o', "m/s/s"),
    ('O', "degC"),
    ('%', "%"),
    ('S', "satellites"),
    ('s', "s"),
    ('q', "rpm"),
    ('r', "rad"),
    ('U', "deglongitude"),
    ('u', "ppm"),
    ('v', "V"),
    ('P', "Pa"),
    ('w', "Ohm"),
    ('W', "Watt"),
    ('X', "W.h"),
    ('y', "l/s"),
    ('Y', "us"),
    ('z', "Hz"),
    ('#', "instance"),
    ('K', "kg"),
    ('R', "kg.m.m"),
];

/// MULT rows: ArduPilot's `log_Multipliers` (`-` none, `?` not worked out: both read as 1).
pub const MULTIPLIERS: &[(char, f64)] = &[
    ('-', 0.0),
    ('?', 1.0),
    ('2', 1e2),
    ('1', 1e1),
    ('0', 1e0),
    ('A', 1e-1),
    ('B', 1e-2),
    ('C', 1e-3),
    ('D', 1e-4),
    ('E', 1e-5),
    ('F', 1e-6),
    ('G', 1e-7),
    ('I', 1e-9),
    ('!', 3.6),
    ('/', 3600.0),
];

/// What a stored value is multiplied by to give the field in its unit (`-` and `?`: 1).
pub fn multiplier(id: u8) -> Option<f64> {
    MULTIPLIERS
        .iter()
        .find(|(c, _)| *c as u32 == u32::from(id))
        .map(|&(_, m)| if m == 0.0 { 1.0 } else { m })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_message_is_well_formed() {
        let mut ids = std::collections::BTreeSet::new();
        let mut names = std::collections::BTreeSet::new();
        for m in MESSAGES {
            assert!(ids.insert(m.id), "{}: id {} twice", m.name, m.id);
            assert!(names.insert(m.name), "{} twice", m.name);
            assert!(m.name.len() <= 4 && !m.name.is_empty(), "{}", m.name);
            assert!(m.format.len() <= 16, "{}: format too long", m.name);
            assert!(m.labels.len() <= 64, "{}: labels too long", m.name);
            let n = m.format.len();
            assert_eq!(m.labels.split(',').count(), n, "{}: labels", m.name);
            assert_eq!(m.units.len(), n, "{}: units", m.name);
            assert_eq!(m.mults.len(), n, "{}: mults", m.name);
            assert!(
                m.record_len() <= 255,
                "{}: {} bytes",
                m.name,
                m.record_len()
            );
            for (i, c) in m.format.bytes().enumerate() {
                assert!(field_size(c) > 0, "{}: format char {}", m.name, c as char);
                let unit = m.units.as_bytes()[i] as char;
                assert!(
                    UNITS.iter().any(|(u, _)| *u == unit),
                    "{}: unit {unit}",
                    m.name
                );
                let mult = m.mults.as_bytes()[i];
                assert!(
                    multiplier(mult).is_some(),
                    "{}: mult {}",
                    m.name,
                    mult as char
                );
            }
            let first = m.labels.split(',').next().unwrap();
            if first == "TimeUS" {
                assert_eq!(&m.format[..1], "Q", "{}: TimeUS is a u64", m.name);
                assert_eq!(&m.units[..1], "s", "{}", m.name);
                assert_eq!(&m.mults[..1], "F", "{}", m.name);
            }
        }
        assert_eq!(MESSAGES[0], FMT);
        assert_eq!(FMT.id, 128, "readers know FMT by its id");
        assert_eq!(FMT.record_len(), 89, "pymavlink's built-in FMT length");
    }

    #[test]
    fn units_and_multipliers_are_unique() {
        let mut seen = std::collections::BTreeSet::new();
        assert!(UNITS.iter().all(|(c, _)| seen.insert(*c)));
        let mut seen = std::collections::BTreeSet::new();
        assert!(MULTIPLIERS.iter().all(|(c, _)| seen.insert(*c)));
        assert!(UNITS.iter().all(|(_, u)| u.len() <= 64));
    }
}
