//! Tells the root package where the FMU binaries it packages are built: a cargo target folder
//! of their own (`<target>/fmu-build`), so that packaging from inside `cargo test` or
//! `cargo run` never waits on the lock of the build that is running it.

use std::path::{Path, PathBuf};

fn main() {
    let out_dir = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    // OUT_DIR is <target>[/<triple>]/<profile>/build/<pkg>-<hash>/out.
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| ancestor_named_target(&out_dir));
    println!("cargo:rustc-env=LUGRE_TARGET_DIR={}", target.display());
    println!("cargo:rerun-if-env-changed=CARGO_TARGET_DIR");
    println!("cargo:rerun-if-changed=build.rs");
}

fn ancestor_named_target(out_dir: &Path) -> PathBuf {
    out_dir
        .ancestors()
        .nth(4)
        .map(Path::to_path_buf)
        .expect("OUT_DIR has the layout cargo documents")
}
