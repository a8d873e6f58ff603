//! Parameter file errors. Each names the file, the key and the offending value.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum ParamError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: PathBuf,
        source: std::io::Error,
    },
    #[error("{file}: not valid TOML: {message}")]
    Syntax { file: PathBuf, message: String },
    /// `hint`: "; did you mean …" or the name's other spelling, or empty.
    #[error("{file}: unknown key `{key}` = {value}{hint}")]
    UnknownKey {
        file: PathBuf,
        key: String,
        value: String,
        hint: String,
    },
    #[error("{file}: missing key `{key}` (value: none)")]
    MissingKey { file: PathBuf, key: String },
    #[error("{file}: key `{key}` = {value}: not a number")]
    NotANumber {
        file: PathBuf,
        key: String,
        value: String,
    },
    /// A line of an ArduPilot parameter file (`.parm`) that cannot be read or whose value is
    /// refused: `message` names the parameter and its value.
    #[error("{file}:{line}: {message}")]
    ParmLine {
        file: PathBuf,
        line: usize,
        message: String,
    },
    #[error("{file}: key `{key}` = {value}: {reason}")]
    Invalid {
        file: PathBuf,
        key: String,
        value: String,
        reason: String,
    },
}
