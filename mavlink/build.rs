//! Generates the Rust bindings of `firedrone.xml` (common.xml plus the launcher) with
//! mavlink-bindgen.
//!
//! The repo holds only our own XML. common.xml and the files it includes come from the mavlink
//! crate's package, found through `cargo metadata`; they are copied next to ours in OUT_DIR
//! because the generator resolves `<include>` relative to the including file.

use std::collections::BTreeSet;
use std::env;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

const DIALECT: &str = "firedrone.xml";

fn main() {
    println!("cargo:rerun-if-changed={DIALECT}");
    println!("cargo:rerun-if-changed=build.rs");
    let out_dir = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let shipped = shipped_definitions();
    // Tests check our ids against every shipped dialect: tell them where those are.
    println!(
        "cargo:rustc-env=FIREDRONE_SHIPPED_DEFINITIONS={}",
        shipped.display()
    );

    let defs = out_dir.join("definitions");
    fs::create_dir_all(&defs).unwrap_or_else(|e| panic!("{}: {e}", defs.display()));
    let ours = defs.join("firedrone.xml");
    copy(Path::new(DIALECT), &ours);
    let mut pending = includes(&ours);
    let mut seen = BTreeSet::new();
    while let Some(name) = pending.pop() {
        if !seen.insert(name.clone()) {
            continue;
        }
        let dest = defs.join(&name);
        copy(&shipped.join(&name), &dest);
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

/// `mavlink/message_definitions/v1.0` inside the mavlink crate's package.
fn shipped_definitions() -> PathBuf {
    let cargo = env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let target = env::var("TARGET").expect("cargo sets TARGET");
    let manifest_dir = env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--offline"])
        .args(["--filter-platform", &target])
        .current_dir(&manifest_dir)
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "cargo metadata: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("cargo metadata prints JSON");
    let manifest = meta["packages"]
        .as_array()
        .and_then(|ps| ps.iter().find(|p| p["name"] == "mavlink"))
        .and_then(|p| p["manifest_path"].as_str())
        .expect("the mavlink package is a dependency");
    let dir = Path::new(manifest)
        .parent()
        .expect("a manifest has a folder")
        .join("mavlink/message_definitions/v1.0");
    assert!(
        dir.join("common.xml").is_file(),
        "{} has no common.xml",
        dir.display()
    );
    dir
}
