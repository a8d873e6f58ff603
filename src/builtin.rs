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

impl Shipped {
    /// The shipped files of this kind: (name, description from the file's `description`).
    pub fn listed(self) -> Vec<(&'static str, String)> {
        self.names()
            .into_iter()
            .map(|name| {
                let text = read(&self.builtin_path(name)).unwrap_or_default();
                (name, description(&text))
            })
            .collect()
    }

    /// The `builtin:` path of the shipped file `name`.
    fn builtin_path(self, name: &str) -> PathBuf {
        PathBuf::from(format!("{PREFIX}{}/{name}.toml", self.dir()))
    }

    /// The keys of this kind's files whose strings name other files, relative to the file.
    fn include_keys(self) -> &'static [&'static str] {
        match self {
            Shipped::Scenario => &["params"],
            Shipped::Training => &[],
        }
    }
}

/// A file's top-level `description`, or "" when it has none.
fn description(text: &str) -> String {
    toml::from_str::<toml::Table>(text)
        .ok()
        .and_then(|t| t.get("description")?.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// What `scenario --list` prints and `--help` ends with: the shipped scenarios and training
/// tasks with their descriptions, the built-in parameter files, and how to copy one.
pub fn listing() -> String {
    let mut out = String::new();
    let section = |out: &mut String, heading: &str, kind: Shipped| {
        out.push_str(heading);
        out.push('\n');
        for (name, description) in kind.listed() {
            out.push_str(&format!("  {name:<22}{description}\n"));
        }
    };
    section(
        &mut out,
        "Shipped scenarios (`scenario NAME`; a copy to edit: `scenario --print NAME > mine.toml`):",
        Shipped::Scenario,
    );
    section(
        &mut out,
        &format!(
            "Shipped training tasks (`run --training NAME`; a copy to edit: \
             `scenario --print {PREFIX}{TRAINING_DIR}/NAME.toml > mine.toml`):"
        ),
        Shipped::Training,
    );
    out.push_str("Built-in parameter files (a copy to edit: `scenario --print builtin:PATH`):\n");
    for name in names().into_iter().filter(|n| kind_of(n).is_none()) {
        out.push_str(&format!("  {PREFIX}{name}\n"));
    }
    out
}

/// The kind of the built-in file at repository path `key`, if it is a scenario or a task.
fn kind_of(key: &str) -> Option<Shipped> {
    [Shipped::Scenario, Shipped::Training]
        .into_iter()
        .find(|k| {
            key.strip_prefix(k.dir())
                .is_some_and(|r| r.starts_with('/'))
        })
}

/// The top-level include key's strings in `text` with their byte spans (quotes included).
#[derive(serde::Deserialize)]
struct Includes {
    #[serde(default)]
    params: Vec<toml::Spanned<String>>,
}

/// `scenario --print NAME`: a shipped scenario by name, or any built-in file by its `builtin:`
/// path, as text that runs when saved anywhere: its relative includes (a scenario's `params`)
/// rewritten to the `builtin:` paths they name, with a comment at the top saying so.
pub fn printable(name: &str) -> Result<String, String> {
    let path = if is_builtin(Path::new(name)) {
        PathBuf::from(name)
    } else if Shipped::Scenario.names().contains(&name) {
        Shipped::Scenario.builtin_path(name)
    } else {
        return Err(format!(
            "{name}: not a shipped scenario ({}) nor a built-in file's path ({})",
            Shipped::Scenario.names().join(", "),
            names()
                .iter()
                .map(|n| format!("{PREFIX}{n}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    };
    let text = read(&path).map_err(|e| e.to_string())?;
    let key = builtin_key(&path).unwrap_or_default();
    let display = format!("{PREFIX}{key}");
    let keys = kind_of(&key).map_or(&[][..], |k| k.include_keys());
    let mut rewrites: Vec<(std::ops::Range<usize>, String, String)> = Vec::new();
    if keys.contains(&"params") {
        let includes: Includes = toml::from_str(&text).map_err(|e| format!("{display}: {e}"))?;
        for p in includes.params {
            let relative = Path::new(p.get_ref());
            if !is_builtin(relative) && !relative.is_absolute() {
                let target = resolve(&path, relative);
                rewrites.push((p.span(), p.get_ref().clone(), target.display().to_string()));
            }
        }
    }
    let mut header =
        format!("# Printed by `firedrone-sitl scenario --print {name}`: the built-in {display}");
    if rewrites.is_empty() {
        header.push_str(".\n");
    } else {
        let was: Vec<String> = rewrites.iter().map(|r| format!("\"{}\"", r.1)).collect();
        header.push_str(&format!(
            ",\n# with its parameter files named by their built-in paths (the shipped file says {},\n\
             # relative to itself), so that this copy runs from any folder.\n",
            was.join(", ")
        ));
    }
    let mut body = text.into_owned();
    for (span, _, target) in rewrites.iter().rev() {
        body.replace_range(span.clone(), &format!("\"{target}\""));
    }
    Ok(header + &body)
}

/// `relative`, a file that `including` names (a scenario's parameter file), resolved beside it
/// and checked to exist. A missing one is refused naming what it was taken for and, when a
/// shipped file has that file name, its `builtin:` path (a shipped scenario copied elsewhere
/// still says `../firedrone.toml`).
pub fn include(including: &Path, relative: &Path) -> Result<PathBuf, String> {
    let resolved = resolve(including, relative);
    if is_builtin(&resolved) {
        return match read(&resolved) {
            Ok(_) => Ok(resolved),
            Err(e) => Err(format!("\"{}\": {e}", relative.display())),
        };
    }
    if resolved.is_file() {
        return Ok(resolved);
    }
    let mut message = format!(
        "\"{}\": no such file (looked for {})",
        relative.display(),
        resolved.display()
    );
    let same_name: Vec<String> = names()
        .into_iter()
        .filter(|n| Path::new(n).file_name() == relative.file_name())
        .map(|n| format!("\"{PREFIX}{n}\""))
        .collect();
    if !same_name.is_empty() {
        message.push_str(&format!(
            "; the shipped file of that name is {}: write that to use the built-in copy \
             (`firedrone-sitl scenario --print` prints a shipped scenario with its paths so)",
            same_name.join(" or ")
        ));
    }
    Err(message)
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

    #[test]
    fn a_copied_scenarios_missing_include_names_the_shipped_file_of_that_name() {
        let dir = tempfile::tempdir().unwrap();
        let copy = dir.path().join("mine.toml");
        let relative = Path::new("../firedrone.toml");
        let looked = dir.path().join("../firedrone.toml");
        assert_eq!(
            include(&copy, relative).unwrap_err(),
            format!(
                "\"../firedrone.toml\": no such file (looked for {}); the shipped file of that \
                 name is \"builtin:params/firedrone.toml\": write that to use the built-in copy \
                 (`firedrone-sitl scenario --print` prints a shipped scenario with its paths so)",
                looked.display()
            )
        );
        let other = include(&copy, Path::new("mine-params.toml")).unwrap_err();
        assert_eq!(
            other,
            format!(
                "\"mine-params.toml\": no such file (looked for {})",
                dir.path().join("mine-params.toml").display()
            )
        );
        // Beside it, it is found; from a built-in scenario, the built-in base.
        std::fs::write(dir.path().join("mine-params.toml"), "").unwrap();
        assert_eq!(
            include(&copy, Path::new("mine-params.toml")).unwrap(),
            dir.path().join("mine-params.toml")
        );
        let shipped = Shipped::Scenario.builtin_path("paper");
        assert_eq!(
            include(&shipped, relative).unwrap(),
            PathBuf::from(DEFAULT_PARAMS)
        );
        assert_eq!(
            include(&shipped, Path::new("../nope.toml")).unwrap_err(),
            format!(
                "\"../nope.toml\": {}",
                read(Path::new("builtin:params/nope.toml")).unwrap_err()
            )
        );
    }

    #[test]
    fn a_printed_scenario_names_its_includes_by_their_builtin_paths() {
        let text = printable("paper").unwrap();
        let shipped = read(&Shipped::Scenario.builtin_path("paper")).unwrap();
        assert!(text.starts_with(
            "# Printed by `firedrone-sitl scenario --print paper`: the built-in \
             builtin:params/scenarios/paper.toml,\n"
        ));
        assert!(
            text.contains(
                "\nparams = [\"builtin:params/firedrone.toml\", \"builtin:params/paper-exact.toml\"]\n"
            ),
            "{text}"
        );
        // Only the includes changed: the rest is the shipped file, byte for byte.
        let body = text.split_once("\n# The paper").unwrap().1;
        let restored = body.replace(
            "[\"builtin:params/firedrone.toml\", \"builtin:params/paper-exact.toml\"]",
            "[\"../firedrone.toml\", \"../paper-exact.toml\"]",
        );
        assert_eq!(format!("\n# The paper{restored}"), format!("\n{shipped}"));
        // A parameter file has no includes: printed as it is under one line.
        let base = printable(DEFAULT_PARAMS).unwrap();
        let (first, rest) = base.split_once('\n').unwrap();
        assert_eq!(
            first,
            "# Printed by `firedrone-sitl scenario --print builtin:params/firedrone.toml`: \
             the built-in builtin:params/firedrone.toml."
        );
        assert_eq!(rest, read(Path::new(DEFAULT_PARAMS)).unwrap());
        let nope = printable("nope").unwrap_err();
        assert!(
            nope.starts_with("nope: not a shipped scenario (paper, paper-wind) nor a built-in"),
            "{nope}"
        );
        assert!(printable("builtin:params/nope.toml").is_err());
    }

    #[test]
    fn the_listing_shows_every_shipped_file_with_its_description() {
        let list = listing();
        for name in scenario_names() {
            let described = Shipped::Scenario.listed();
            let (_, description) = described.iter().find(|d| d.0 == name).unwrap();
            assert!(!description.is_empty(), "{name} has a description");
            assert!(
                list.contains(&format!("  {name:<22}{description}\n")),
                "{list}"
            );
        }
        assert!(list.contains("  paper-windy-gps-loss  The paper's window shot in a 6 m/s"));
        assert!(list.contains("  builtin:params/paper-exact.toml\n"));
        assert!(!list.contains("  builtin:params/scenarios/"), "{list}");
    }
}
