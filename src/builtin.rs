//! Files the binary carries: everything under `params/` is compiled in, so an installed
//! binary runs in any folder. `params/` stays the source: these are its bytes, unchanged.
//!
//! A built-in file is named by a path starting with `builtin:` (`builtin:params/firedrone.toml`);
//! such paths are joined and read like files, `..` included, so a built-in scenario's
//! `params = ["../firedrone.toml"]` finds the built-in base.

use std::borrow::Cow;
use std::path::{Path, PathBuf};

/// The prefix that names a built-in file.
pub const PREFIX: &str = "builtin:";

/// The default parameter set (the vehicle of Table 1).
pub const DEFAULT_PARAMS: &str = "builtin:params/firedrone.toml";

/// Every built-in file, by its path in the repository.
const FILES: &[(&str, &str)] = &[
    (
        "params/firedrone.toml",
        include_str!("../params/firedrone.toml"),
    ),
    (
        "params/firedrone-typical-cq.toml",
        include_str!("../params/firedrone-typical-cq.toml"),
    ),
    (
        "params/paper-exact.toml",
        include_str!("../params/paper-exact.toml"),
    ),
    (
        "params/scenarios/paper.toml",
        include_str!("../params/scenarios/paper.toml"),
    ),
    (
        "params/scenarios/paper-wind.toml",
        include_str!("../params/scenarios/paper-wind.toml"),
    ),
    (
        "params/training/paper.toml",
        include_str!("../params/training/paper.toml"),
    ),
    (
        "params/training/paper-windy-gps-loss.toml",
        include_str!("../params/training/paper-windy-gps-loss.toml"),
    ),
];

/// Where the shipped scenarios live (built-in and in the repository).
const SCENARIO_DIR: &str = "params/scenarios";
/// Where the shipped training tasks live.
const TRAINING_DIR: &str = "params/training";

/// The repository path of a built-in file named by `path`, `..` and `.` resolved; None when
/// `path` does not start with `builtin:`.
fn builtin_key(path: &Path) -> Option<String> {
    let rest = path.to_str()?.strip_prefix(PREFIX)?;
    let mut parts: Vec<&str> = Vec::new();
    for part in rest.split('/') {
        match part {
            "" | "." => {}
            ".." => {
                parts.pop();
            }
            p => parts.push(p),
        }
    }
    Some(parts.join("/"))
}

/// Whether `path` names a built-in file (existing or not).
pub fn is_builtin(path: &Path) -> bool {
    builtin_key(path).is_some()
}

/// The text of a file on disk or built in.
pub fn read(path: &Path) -> std::io::Result<Cow<'static, str>> {
    match builtin_key(path) {
        Some(key) => FILES
            .iter()
            .find(|(name, _)| *name == key)
            .map(|(_, text)| Cow::Borrowed(*text))
            .ok_or_else(|| {
                std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    format!("no built-in file {key} (built in: {})", names().join(", ")),
                )
            }),
        None => std::fs::read_to_string(path).map(Cow::Owned),
    }
}

/// `path`'s `relative` file: a sibling on disk, or within the built-in files. An absolute or
/// `builtin:` path is taken as it is.
pub fn resolve(dir_of: &Path, relative: &Path) -> PathBuf {
    if is_builtin(relative) || relative.is_absolute() {
        return relative.to_path_buf();
    }
    let dir = dir_of.parent().unwrap_or(Path::new("."));
    if is_builtin(dir_of) {
        // Path::join would treat `builtin:` as an ordinary folder name; keep it a prefix.
        let joined = PathBuf::from(format!("{}/{}", dir.display(), relative.display()));
        let key = builtin_key(&joined).unwrap_or_default();
        PathBuf::from(format!("{PREFIX}{key}"))
    } else {
        dir.join(relative)
    }
}

/// Every built-in file's repository path.
pub fn names() -> Vec<&'static str> {
    FILES.iter().map(|(name, _)| *name).collect()
}

/// The names of the shipped files in `dir` (`paper`, …).
fn shipped_names(dir: &str) -> Vec<&'static str> {
    FILES
        .iter()
        .filter_map(|(name, _)| name.strip_prefix(dir)?.strip_prefix('/'))
        .filter_map(|name| name.strip_suffix(".toml"))
        .collect()
}

/// A file given on the command line: a file if one exists at that path, else a shipped one
/// by name (`paper` → `builtin:DIR/paper.toml`). A folder of the same name (the output of
/// `scenario paper --out paper`) does not hide the shipped file.
fn shipped(dir: &str, name_or_path: &str) -> PathBuf {
    let path = Path::new(name_or_path);
    if path.is_file() || is_builtin(path) {
        return path.to_path_buf();
    }
    if shipped_names(dir).contains(&name_or_path) {
        return PathBuf::from(format!("{PREFIX}{dir}/{name_or_path}.toml"));
    }
    path.to_path_buf()
}

/// A kind of shipped file that the command line names: a file if one exists at that path, else a
/// shipped one by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shipped {
    Scenario,
    Training,
}

impl Shipped {
    fn dir(self) -> &'static str {
        match self {
            Shipped::Scenario => SCENARIO_DIR,
            Shipped::Training => TRAINING_DIR,
        }
    }

    /// What an error calls one.
    fn noun(self) -> &'static str {
        match self {
            Shipped::Scenario => "scenario",
            Shipped::Training => "training task",
        }
    }

    /// The shipped files' names (`paper`, …).
    pub fn names(self) -> Vec<&'static str> {
        shipped_names(self.dir())
    }

    /// The file `name_or_path` names (which may not exist).
    pub fn path(self, name_or_path: &str) -> PathBuf {
        shipped(self.dir(), name_or_path)
    }

    /// The file `name_or_path` names, refused (listing the shipped names) when it is neither a
    /// file nor a shipped one.
    pub fn find(self, name_or_path: &str) -> Result<PathBuf, String> {
        let path = self.path(name_or_path);
        if path.is_file() || is_builtin(&path) {
            Ok(path)
        } else {
            Err(format!(
                "{name_or_path}: no such file, and no shipped {} of that name (shipped: {})",
                self.noun(),
                self.names().join(", ")
            ))
        }
    }
}

/// The shipped scenarios' names (`paper`, …).
pub fn scenario_names() -> Vec<&'static str> {
    Shipped::Scenario.names()
}

/// A scenario by path or shipped name.
pub fn scenario(name_or_path: &str) -> PathBuf {
    Shipped::Scenario.path(name_or_path)
}

/// The shipped training tasks' names (`paper`, `paper-windy-gps-loss`).
pub fn training_names() -> Vec<&'static str> {
    Shipped::Training.names()
}

/// A training task by path or shipped name.
pub fn training(name_or_path: &str) -> PathBuf {
    Shipped::Training.path(name_or_path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_shipped_name_or_a_file_is_found_and_anything_else_refused_with_the_list() {
        assert_eq!(
            Shipped::Scenario.find("paper").unwrap(),
            PathBuf::from("builtin:params/scenarios/paper.toml")
        );
        assert_eq!(
            Shipped::Training.find("paper-windy-gps-loss").unwrap(),
            PathBuf::from("builtin:params/training/paper-windy-gps-loss.toml")
        );
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("mine.toml");
        std::fs::write(&file, "").unwrap();
        let named = file.to_str().unwrap();
        assert_eq!(Shipped::Training.find(named).unwrap(), file);
        assert_eq!(
            Shipped::Scenario.find("nope").unwrap_err(),
            "nope: no such file, and no shipped scenario of that name (shipped: paper, paper-wind)"
        );
        assert_eq!(
            Shipped::Training.find("nope").unwrap_err(),
            "nope: no such file, and no shipped training task of that name \
             (shipped: paper, paper-windy-gps-loss)"
        );
    }
}
