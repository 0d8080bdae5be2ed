//! The `lugre-servo` command does not depend on the tree it was built in: a copy of the binary,
//! run in a folder outside any checkout, writes its outputs into that folder, builds the FMUs
//! from the checkout `--workspace` names, and without one says clearly that it needs one.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A copy of the binary in a fresh folder outside the checkout, and that folder.
fn copied_binary(name: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("lugre-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("bin")).unwrap();
    let exe = dir.join("bin/lugre-servo");
    std::fs::copy(env!("CARGO_BIN_EXE_lugre-servo"), &exe).unwrap();
    let work = dir.join("work");
    std::fs::create_dir_all(&work).unwrap();
    (exe, work)
}

fn run(exe: &Path, cwd: &Path, args: &[&str]) -> Output {
    Command::new(exe)
        .args(args)
        .current_dir(cwd)
        .env_remove("CARGO_TARGET_DIR")
        .output()
        .unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn outside_a_checkout_packaging_fails_with_the_reason_and_writes_nothing() {
    let (exe, work) = copied_binary("outside");
    let out = run(&exe, &work, &["package"]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        err.contains("is not inside a lugre-servo checkout"),
        "{err}"
    );
    assert!(err.contains("--workspace DIR"), "{err}");
    assert!(
        !err.contains("left out"),
        "the one cause, not a missing toolchain: {err}"
    );
    assert!(!work.join("target").exists(), "nothing is written");

    let out = run(
        &exe,
        &work,
        &["--workspace", work.to_str().unwrap(), "package"],
    );
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(err.contains("not a lugre-servo checkout"), "{err}");
}

#[test]
fn help_says_where_the_outputs_go() {
    let (exe, work) = copied_binary("help");
    let help = String::from_utf8(run(&exe, &work, &["--help"]).stdout).unwrap();
    assert!(help.contains("of the current directory"), "{help}");
    assert!(help.contains("--workspace"), "{help}");
    for command in ["package", "paper", "sweep", "cross-masters"] {
        let help = String::from_utf8(run(&exe, &work, &[command, "--help"]).stdout).unwrap();
        assert!(
            help.contains("in the current directory"),
            "{command}: {help}"
        );
    }
}

#[test]
fn a_copied_binary_writes_into_the_current_directory_and_builds_from_the_named_checkout() {
    let reference = common::fmu_dir();
    let (exe, work) = copied_binary("package");
    let ws = workspace();
    let out = run(
        &exe,
        &work,
        &["--workspace", ws.to_str().unwrap(), "package"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    for archive in [
        "LuGreMover.fmu",
        "AdaptiveController.fmu",
        "LuGreServo.ssp",
        "3.0/LuGreMover.fmu",
    ] {
        let written = work.join("target/fmu").join(archive);
        let bytes =
            std::fs::read(&written).unwrap_or_else(|e| panic!("{}: {e}", written.display()));
        // The same build as the tests' own packaging: archives are reproducible.
        assert!(
            bytes == std::fs::read(reference.join(archive)).unwrap(),
            "{archive}"
        );
    }

    // A command that needs no checkout reads its default input from the current directory too.
    let out = run(&exe, &work, &["open-loop", "--t-end", "0.01"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let csv = String::from_utf8(out.stdout).unwrap();
    assert!(csv.starts_with("t,"), "{csv}");
    assert_eq!(
        csv.lines().count(),
        12,
        "a header and t = 0 ... 10 ms: {csv}"
    );
    let _ = std::fs::remove_dir_all(work.parent().unwrap());
}
