//! ArduPilot parameter files (`.parm`, `.param`): what MAVProxy's `param save` writes, ArduPilot
//! SITL's `--defaults` reads and Mission Planner exchanges. A line is `NAME VALUE` or
//! `NAME,VALUE` (spaces, tabs or a comma between), `#` starts a comment, the names are MAVLink
//! names and the values are in MAVLink units (centimetres where ArduPilot speaks them). As
//! ArduPilot does, names this vehicle does not have are skipped, all in one warning.

use std::path::Path;

use super::error::ParamError;
use super::names::mav_name_hint;
use super::registry::{PARAMS, format_number, index_of_mav_name};

/// A file's known lines as (registry index, value in file units), and the warning naming the
/// lines skipped.
pub type Resolved = (Vec<(usize, f64)>, Option<String>);

/// One `NAME VALUE` line.
#[derive(Clone, Debug, PartialEq)]
pub struct ParmLine {
    /// 1-based, as an editor shows it.
    pub line: usize,
    pub name: String,
    pub value: f64,
}

/// Whether `path` (with its `text`) is a parameter file of ArduPilot's kind rather than TOML:
/// by its extension, else by its first line that is not a comment (`NAME VALUE` is not TOML).
pub fn is_parm(path: &Path, text: &str) -> bool {
    match path.extension().and_then(|e| e.to_str()) {
        Some("parm" | "param" | "params") => true,
        Some("toml") => false,
        _ => text
            .lines()
            .map(str::trim)
            .find(|l| !l.is_empty() && !l.starts_with('#'))
            .is_some_and(|l| !l.starts_with('[') && !l.contains('=')),
    }
}

/// The file's lines, or the first that is not `NAME VALUE` (its number and what is wrong).
pub fn parse(text: &str) -> Result<Vec<ParmLine>, (usize, String)> {
    let mut out = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        // A comment may also follow the value; names and numbers never hold a '#'.
        let content = raw.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        let words: Vec<&str> = content
            .split([' ', '\t', ','])
            .filter(|w| !w.is_empty())
            .collect();
        // ArduPilot's defaults files may mark a value read-only; here every file value is a
        // value, so the mark is accepted and changes nothing.
        let (name, value) = match words[..] {
            [name, value] | [name, value, "@READONLY"] => (name, value),
            _ => return Err((line, format!("not NAME VALUE: {content}"))),
        };
        let value: f64 = value
            .parse()
            .map_err(|_| (line, format!("{name} {value}: not a number")))?;
        out.push(ParmLine {
            line,
            name: name.to_string(),
            value,
        });
    }
    Ok(out)
}

/// A `.parm` file read against the registry: each known line as (registry index, value in
/// file units, line), in file order, and the warning naming the lines skipped (None if none).
/// A value out of range is refused with the file, line, name and value.
pub fn resolve(path: &Path, text: &str) -> Result<Resolved, ParamError> {
    let lines = parse(text).map_err(|(line, message)| ParamError::ParmLine {
        file: path.to_path_buf(),
        line,
        message,
    })?;
    let mut known = Vec::new();
    let mut unknown = Vec::new();
    for l in lines {
        let Some(index) = index_of_mav_name(&l.name) else {
            unknown.push(format!(
                "{} (line {}{})",
                l.name,
                l.line,
                mav_name_hint(&l.name)
            ));
            continue;
        };
        let def = &PARAMS[index];
        let value = l.value / def.mav_scale;
        def.check(value).map_err(|reason| {
            let as_file = if def.mav_scale == 1.0 {
                String::new()
            } else {
                format!(" (`{}` = {} {})", def.key, format_number(value), def.unit)
            };
            ParamError::ParmLine {
                file: path.to_path_buf(),
                line: l.line,
                message: format!("{} {}{as_file}: {reason}", l.name, format_number(l.value)),
            }
        })?;
        known.push((index, value));
    }
    let warning = (!unknown.is_empty()).then(|| {
        format!(
            "{}: skipped {} parameter{} this vehicle does not have: {}",
            path.display(),
            unknown.len(),
            if unknown.len() == 1 { "" } else { "s" },
            unknown.join(", ")
        )
    });
    Ok((known, warning))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_as_mavproxy_and_arducopter_write_them() {
        let text = "# saved\nFRAME_CLASS      1\nSIM_WIND_SPD,7.5\n\tLNCH_ROUNDS\t2 # two\n\
                    RTL_ALT 1500 @READONLY\n";
        let lines = parse(text).unwrap();
        let got: Vec<(usize, &str, f64)> = lines
            .iter()
            .map(|l| (l.line, l.name.as_str(), l.value))
            .collect();
        assert_eq!(
            got,
            [
                (2, "FRAME_CLASS", 1.0),
                (3, "SIM_WIND_SPD", 7.5),
                (4, "LNCH_ROUNDS", 2.0),
                (5, "RTL_ALT", 1500.0)
            ]
        );
        assert_eq!(
            parse("A 1 2\n").unwrap_err(),
            (1, "not NAME VALUE: A 1 2".into())
        );
        assert_eq!(
            parse("\nA x\n").unwrap_err(),
            (2, "A x: not a number".into())
        );
    }

    #[test]
    fn the_kind_of_file_is_told_by_extension_then_by_its_first_line() {
        assert!(is_parm(Path::new("a.parm"), "[x]\n"));
        assert!(is_parm(Path::new("a.param"), ""));
        assert!(!is_parm(Path::new("a.toml"), "A 1\n"));
        assert!(is_parm(Path::new("saved.txt"), "# c\nFRAME_CLASS 1\n"));
        assert!(!is_parm(
            Path::new("overlay"),
            "# c\n[wind]\nspeed_mps = 1\n"
        ));
        assert!(!is_parm(Path::new("overlay"), "wind.speed_mps = 1\n"));
    }

    #[test]
    fn units_are_mavlinks_and_unknown_names_are_one_warning() {
        let path = Path::new("x.parm");
        let (known, warning) = resolve(
            path,
            "RTL_ALT 1500\nSIM_WIND_SPDD 3\nNO_SUCH_THING_AT_ALL 1\n",
        )
        .unwrap();
        let rtl = index_of_mav_name("RTL_ALT").unwrap();
        assert_eq!(known, [(rtl, 15.0)]);
        assert_eq!(
            warning.unwrap(),
            "x.parm: skipped 2 parameters this vehicle does not have: SIM_WIND_SPDD (line 2; \
             did you mean `SIM_WIND_SPD`?), NO_SUCH_THING_AT_ALL (line 3)"
        );
        let bad = resolve(path, "# a\nWPNAV_SPEED 90000\n")
            .unwrap_err()
            .to_string();
        assert!(
            bad.starts_with("x.parm:2: WPNAV_SPEED 90000 (`limits.speed_xy_mps` = 900 m/s): must be in (0, 50] m/s"),
            "{bad}"
        );
        let bad = resolve(path, "SIM_WIND_SPD -1\n").unwrap_err().to_string();
        assert!(
            bad.starts_with("x.parm:1: SIM_WIND_SPD -1: must be in [0, 100] m/s"),
            "{bad}"
        );
    }
}
