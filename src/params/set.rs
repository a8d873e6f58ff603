//! A full set of parameter values, read from a base file and optional overlays.

use std::path::{Path, PathBuf};

use super::error::ParamError;
use super::names::file_key_hint;
use super::registry::{Key, LINKED, PARAMS, ParamDef, format_number, index_of, linked};

/// One value per registry entry, with the file it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamSet {
    values: Vec<f64>,
    origin: Vec<usize>,
    files: Vec<PathBuf>,
    /// What reading the files skipped, one sentence per file (names an ArduPilot parameter
    /// file had that this vehicle does not).
    warnings: Vec<String>,
}

impl ParamSet {
    /// Reads `files` in order: the first must set every parameter; each later one (an overlay)
    /// may set any of them. A file is TOML (file keys, file units) or an ArduPilot parameter
    /// file (`.parm`: MAVLink names and units; see [`super::parm`]). Unknown TOML keys,
    /// non-numbers and out-of-range values are refused; unknown `.parm` names are skipped and
    /// listed in [`ParamSet::warnings`].
    pub fn load<P: AsRef<Path>>(files: &[P]) -> Result<Self, ParamError> {
        let mut values: Vec<Option<(f64, usize)>> = vec![None; PARAMS.len()];
        let mut paths = Vec::new();
        let mut warnings = Vec::new();
        for (n, file) in files.iter().enumerate() {
            let path = file.as_ref().to_path_buf();
            let text = crate::builtin::read(&path).map_err(|source| ParamError::Io {
                file: path.clone(),
                source,
            })?;
            if super::parm::is_parm(&path, &text) {
                let (known, warning) = super::parm::resolve(&path, &text)?;
                for (i, value) in known {
                    values[i] = Some((value, n));
                }
                warnings.extend(warning);
            } else {
                for (key, value) in parse_flat(&path, &text)? {
                    values_set(&mut values, &path, n, &key, &value)?;
                }
            }
            paths.push(path);
        }
        let base = paths.first().cloned().unwrap_or_default();
        let mut out = Self {
            values: Vec::new(),
            origin: Vec::new(),
            files: paths,
            warnings,
        };
        // A renamed parameter's two names agree: the later file wins; one file may not set
        // them to different values.
        for &(old, new, inverted) in LINKED {
            let (io, inew) = (old.index(), new.index());
            let (Some((vo, fo)), Some((vn, fnew))) = (values[io], values[inew]) else {
                continue;
            };
            let from_old = if inverted { 1.0 - vo } else { vo };
            if from_old.to_bits() == vn.to_bits() {
                continue;
            }
            if fo > fnew {
                values[inew] = Some((from_old, fo));
            } else if fnew > fo {
                values[io] = Some((if inverted { 1.0 - vn } else { vn }, fnew));
            } else {
                return Err(ParamError::Invalid {
                    file: out.files[fo].clone(),
                    key: old.to_string(),
                    value: format_number(vo),
                    reason: format!(
                        "disagrees with `{new}` = {} (the same parameter under its ArduPilot 4.6 name{})",
                        format_number(vn),
                        if inverted { ", inverted" } else { "" }
                    ),
                });
            }
        }
        for (def, v) in PARAMS.iter().zip(values) {
            let (value, origin) = v.ok_or_else(|| ParamError::MissingKey {
                file: base.clone(),
                key: def.key.to_string(),
            })?;
            out.values.push(value);
            out.origin.push(origin);
        }
        Ok(out)
    }

    /// What reading the files skipped (one sentence per file; empty when nothing was).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The value of `key`.
    pub fn get(&self, key: Key) -> f64 {
        self.values[key.index()]
    }

    /// The file that set `key`.
    pub fn origin(&self, key: Key) -> &Path {
        &self.files[self.origin[key.index()]]
    }

    /// Changes parameter `index` (registry order) to `value` if it is in range; the change is
    /// attributed to `origin` (e.g. the state file it will be persisted to).
    pub fn set(&mut self, index: usize, value: f64, origin: &Path) -> Result<(), String> {
        let def = PARAMS
            .get(index)
            .ok_or_else(|| format!("no parameter #{index}"))?;
        def.check(value)?;
        let file = match self.files.iter().position(|f| f == origin) {
            Some(i) => i,
            None => {
                self.files.push(origin.to_path_buf());
                self.files.len() - 1
            }
        };
        self.values[index] = value;
        self.origin[index] = file;
        if let Some((other, v)) = linked(index, value) {
            self.values[other] = v;
            self.origin[other] = file;
        }
        Ok(())
    }

    /// Value by registry index.
    pub fn value(&self, index: usize) -> f64 {
        self.values[index]
    }

    /// The values that differ from `base`, as a TOML overlay (sections as in `params/`).
    pub fn overlay_against(&self, base: &ParamSet) -> String {
        let mut sections: Vec<(&str, Vec<String>)> = Vec::new();
        for (i, def) in PARAMS.iter().enumerate() {
            if self.values[i].to_bits() == base.values[i].to_bits() {
                continue;
            }
            let (section, name) = def
                .key
                .name()
                .split_once('.')
                .unwrap_or(("", def.key.name()));
            let line = format!("{name} = {:?}", self.values[i]);
            match sections.iter_mut().find(|(s, _)| *s == section) {
                Some((_, lines)) => lines.push(line),
                None => sections.push((section, vec![line])),
            }
        }
        let mut out = String::from(
            "# Parameters changed over MAVLink (an overlay on the vehicle's files).\n",
        );
        for (section, lines) in sections {
            out.push_str(&format!("\n[{section}]\n"));
            for l in lines {
                out.push_str(&l);
                out.push('\n');
            }
        }
        out
    }

    /// Every (definition, value), in registry order.
    pub fn iter(&self) -> impl Iterator<Item = (&'static ParamDef, f64)> + '_ {
        PARAMS.iter().zip(self.values.iter().copied())
    }

    /// An error about `key`'s current value, naming the file that set it.
    pub fn invalid(&self, key: Key, reason: impl Into<String>) -> ParamError {
        ParamError::Invalid {
            file: self.origin(key).to_path_buf(),
            key: key.to_string(),
            value: format_number(self.get(key)),
            reason: reason.into(),
        }
    }
}

fn values_set(
    values: &mut [Option<(f64, usize)>],
    path: &Path,
    file_index: usize,
    key: &str,
    value: &toml::Value,
) -> Result<(), ParamError> {
    let Some(i) = index_of(key) else {
        return Err(ParamError::UnknownKey {
            file: path.to_path_buf(),
            key: key.to_string(),
            value: value.to_string(),
            hint: file_key_hint(key),
        });
    };
    let number = match value {
        toml::Value::Integer(n) => *n as f64,
        toml::Value::Float(x) => *x,
        other => {
            return Err(ParamError::NotANumber {
                file: path.to_path_buf(),
                key: key.to_string(),
                value: other.to_string(),
            });
        }
    };
    PARAMS[i]
        .check(number)
        .map_err(|reason| ParamError::Invalid {
            file: path.to_path_buf(),
            key: key.to_string(),
            value: format_number(number),
            reason,
        })?;
    values[i] = Some((number, file_index));
    Ok(())
}

/// The file's tables flattened to `section.name` keys, in file order.
fn parse_flat(path: &Path, text: &str) -> Result<Vec<(String, toml::Value)>, ParamError> {
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| ParamError::Syntax {
            file: path.to_path_buf(),
            message: e.to_string(),
        })?;
    let mut out = Vec::new();
    for (section, body) in table {
        match body {
            toml::Value::Table(entries) => {
                for (name, value) in entries {
                    out.push((format!("{section}.{name}"), value));
                }
            }
            other => out.push((section, other)),
        }
    }
    Ok(out)
}

impl ParamSet {
    /// The parameter table a person reads (`firedrone-sitl params`): MAVLink name, file key,
    /// value and unit as in the files, valid range, meaning, and the file that set it.
    pub fn render_table(&self) -> String {
        let mut out = format!(
            "{:<16} {:<40} {:>12} {:<10} {:<22} {}\n",
            "NAME", "KEY", "VALUE", "UNIT", "RANGE", "MEANING"
        );
        for (i, (def, value)) in self.iter().enumerate() {
            let scale = mavlink_scale_note(def);
            out.push_str(&format!(
                "{:<16} {:<40} {:>12} {:<10} {:<22} {}{scale} [{}]\n",
                def.mav_name,
                def.key,
                format_number(value),
                def.unit,
                def.range(),
                def.meaning(),
                self.files[self.origin[i]].display()
            ));
        }
        out
    }
}

/// The README's parameter table (Markdown): file key, MAVLink name, default, unit, range,
/// meaning, and whether the value is the paper's (Table 1) or assumed, read from the comment
/// after each value in `base_text` (the base file's text).
pub fn markdown_table(set: &ParamSet, base_text: &str) -> String {
    let mut section = "";
    let mut sources = std::collections::BTreeMap::new();
    for line in base_text.lines() {
        let line = line.trim();
        if let Some(s) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            section = s;
            continue;
        }
        if let Some((key, rest)) = line.split_once('=') {
            let comment = rest.split_once('#').map_or("", |(_, c)| c.trim());
            let source = if comment.starts_with("Table 1") {
                "Table 1"
            } else {
                "assumed"
            };
            sources.insert(format!("{section}.{}", key.trim()), source);
        }
    }
    let mut out = String::from(
        "| file key | MAVLink name | default | unit (file) | range | meaning | source |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for (def, value) in set.iter() {
        let scale = mavlink_scale_note(def);
        out.push_str(&format!(
            "| `{}` | `{}` | {} | {} | {} | {}{scale} | {} |\n",
            def.key,
            def.mav_name,
            format_number(value),
            def.unit,
            def.range(),
            def.meaning().replace('|', "\\|"),
            sources.get(def.key.name()).copied().unwrap_or("assumed"),
        ));
    }
    out
}

/// " (×100 on MAVLink)" for a parameter ArduPilot speaks in centi-units, else nothing.
fn mavlink_scale_note(def: &ParamDef) -> String {
    if def.mav_scale == 1.0 {
        String::new()
    } else {
        format!(" (×{} on MAVLink)", def.mav_scale)
    }
}

/// A parameter that must be a whole number (an enumeration or a bit mask).
pub(super) fn whole(p: &ParamSet, key: Key) -> Result<i64, ParamError> {
    let v = p.get(key);
    if v.fract() != 0.0 {
        return Err(p.invalid(key, "must be a whole number"));
    }
    Ok(v as i64)
}
