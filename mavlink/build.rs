//! Generates the Rust bindings of `firedrone.xml` (ardupilotmega.xml plus the launcher) with
//! mavlink-bindgen.
//!
//! The build reads only files in this crate: our own XML and, under `message_definitions/v1.0`,
//! the upstream definitions it includes, pinned byte for byte to the mavlink crate's copies
//! (`tests/dialect.rs` proves it). It never asks cargo about other packages, so a clean clone
//! with an empty cargo cache builds. They are copied next to ours in OUT_DIR because the
//! generator resolves `<include>` relative to the including file.

use std::collections::BTreeSet;
use std::env;
use std::fs;
use std::path::{Path, PathBuf};

const DIALECT: &str = "firedrone.xml";
const PINNED: &str = "message_definitions/v1.0";

fn main() {
    println!("cargo:rerun-if-changed={DIALECT}");
    println!("cargo:rerun-if-changed={PINNED}");
    println!("cargo:rerun-if-changed=build.rs");
    let out_dir = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    // The test that compares the pinned files with the mavlink crate's asks cargo for that
    // crate's package; it needs the platform the build was for.
    let target = env::var("TARGET").expect("cargo sets TARGET");
    println!("cargo:rustc-env=FIREDRONE_BUILD_TARGET={target}");

    let defs = out_dir.join("definitions");
    fs::create_dir_all(&defs).unwrap_or_else(|e| panic!("{}: {e}", defs.display()));
    let ours = defs.join(DIALECT);
    copy(Path::new(DIALECT), &ours);
    let mut pending = includes(&ours);
    let mut seen = BTreeSet::new();
    while let Some(name) = pending.pop() {
        if !seen.insert(name.clone()) {
            continue;
        }
        let dest = defs.join(&name);
        copy(&Path::new(PINNED).join(&name), &dest);
        pending.extend(includes(&dest));
    }

    let bindings = out_dir.join("dialect");
    fs::create_dir_all(&bindings).unwrap_or_else(|e| panic!("{}: {e}", bindings.display()));
    mavlink_bindgen::generate(
        mavlink_bindgen::XmlDefinitions::Files(vec![ours]),
        &bindings,
    )
    .unwrap_or_else(|e| panic!("mavlink-bindgen on {DIALECT}: {e}"));
    // Our own module file instead of the generated mod.rs, which gates every dialect behind a
    // `dialect-*` cargo feature this crate does not have.
    let module = bindings.join("module.rs");
    fs::write(&module, "pub mod firedrone;\n")
        .unwrap_or_else(|e| panic!("{}: {e}", module.display()));
}

fn copy(from: &Path, to: &Path) {
    fs::copy(from, to)
        .unwrap_or_else(|e| panic!("copy {} → {}: {e}", from.display(), to.display()));
}

/// The file names in a definition file's `<include>` elements.
fn includes(file: &Path) -> Vec<String> {
    let text = fs::read_to_string(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    text.split("<include>")
        .skip(1)
        .filter_map(|rest| rest.split_once("</include>"))
        .map(|(name, _)| name.trim().to_string())
        .collect()
}
