//! Building the FMU cdylibs so that they load on any x86-64 Linux with glibc 2.17 or later
//! (manylinux2014), export the FMI functions and nothing else, and carry no debug info.
//!
//! - `cargo zigbuild --target x86_64-unknown-linux-gnu.2.17` links against glibc 2.17's symbol
//!   versions with zig's linker (cargo-zigbuild and ziglang from the Python registry, installed
//!   into `fmpy-checks/.venv` by `scripts/setup.sh`). Without them the build stops with an error
//!   that says so: it never falls back to a build for the host's glibc.
//! - A version script `{ global: fmi2*; local: *; };` (`fmi3*` for the FMI 3.0 binaries) next
//!   to rustc's own hides every other symbol (fmi-sys's `callback_log` among them).
//! - The packaged copies are stripped of debug info with `objcopy --strip-debug`; the unstripped
//!   ones stay where cargo wrote them, `<target>/fmu-build/x86_64-unknown-linux-gnu/release/`,
//!   for debugging.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The Rust target and the glibc version the binaries are linked for.
pub const TARGET: &str = "x86_64-unknown-linux-gnu";
pub const GLIBC: &str = "2.17";

/// The version script that exports the functions of one FMI version (`prefix` "fmi2" or
/// "fmi3") and nothing else.
fn version_script(prefix: &str) -> String {
    format!("{{ global: {prefix}*; local: *; }};\n")
}

/// cargo-zigbuild sets `BINDGEN_EXTRA_CLANG_ARGS_<target>` to `-nostdinc` and zig's libc
/// headers, where clang's own `stddef.h` is missing (ziglang 0.17), so fmi-sys's bindgen fails.
/// The bindings do not depend on the libc (they are the FMI headers' types), so the cargo that
/// cargo-zigbuild runs is this wrapper, which drops those arguments.
const CARGO_WRAPPER: &str = "#!/bin/sh\n\
    # Written by lugre-servo's packager (src/package/binaries.rs).\n\
    unset BINDGEN_EXTRA_CLANG_ARGS_x86_64_unknown_linux_gnu\n\
    exec \"$LUGRE_REAL_CARGO\" \"$@\"\n";

/// The venv whose `bin/` holds cargo-zigbuild and the python that runs ziglang.
fn venv_bin() -> PathBuf {
    super::paths::workspace_root().join("fmpy-checks/.venv/bin")
}

fn write_file(path: &Path, text: &str, mode: u32) -> Result<(), String> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode))
        .map_err(|e| format!("cannot chmod {}: {e}", path.display()))
}

/// Runs cargo-zigbuild for `packages` into `build_dir`, exporting the symbols that start with
/// `exports` ("fmi2", "fmi3"); returns the folder of the unstripped libraries.
pub fn zigbuild(build_dir: &Path, packages: &[String], exports: &str) -> Result<PathBuf, String> {
    let bin = venv_bin();
    let zigbuild = bin.join("cargo-zigbuild");
    if !zigbuild.is_file() {
        return Err(format!(
            "{} not found: the FMU binaries are linked for glibc {GLIBC} with cargo-zigbuild and \
             zig (PyPI packages cargo-zigbuild and ziglang); run scripts/setup.sh to install them",
            zigbuild.display()
        ));
    }
    std::fs::create_dir_all(build_dir)
        .map_err(|e| format!("cannot create {}: {e}", build_dir.display()))?;
    let map = build_dir.join(format!("{exports}-exports.map"));
    write_file(&map, &version_script(exports), 0o644)?;
    let wrapper = build_dir.join("cargo-for-zigbuild.sh");
    write_file(&wrapper, CARGO_WRAPPER, 0o755)?;
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let path = std::env::var_os("PATH").unwrap_or_default();
    let path = std::env::join_paths(std::iter::once(bin).chain(std::env::split_paths(&path)))
        .map_err(|e| format!("PATH: {e}"))?;
    let rustflags = format!(
        "-C\x1flink-arg=-Wl,--version-script={}\x1f-C\x1fstrip=none",
        map.display()
    );
    let mut cmd = Command::new(&zigbuild);
    cmd.current_dir(super::paths::workspace_root())
        .args(["zigbuild", "--release", "--lib", "--locked", "--target"])
        .arg(format!("{TARGET}.{GLIBC}"))
        .env("CARGO_TARGET_DIR", build_dir)
        .env("CARGO", &wrapper)
        .env("LUGRE_REAL_CARGO", cargo)
        // zig runs as `python3 -m ziglang` from the venv.
        .env("PATH", path)
        // A cdylib must not inherit flags meant for the outer build (coverage, sanitizers).
        .env_remove("RUSTFLAGS")
        .env("CARGO_ENCODED_RUSTFLAGS", rustflags);
    for p in packages {
        cmd.args(["-p", p]);
    }
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run {}: {e}", zigbuild.display()))?;
    if !status.success() {
        return Err(format!(
            "cargo zigbuild of the FMU binaries for glibc {GLIBC} failed ({status})"
        ));
    }
    Ok(build_dir.join(TARGET).join("release"))
}

/// `objcopy --strip-debug` of `from` into `to`.
pub fn strip_debug(from: &Path, to: &Path) -> Result<(), String> {
    let status = Command::new("objcopy")
        .arg("--strip-debug")
        .arg(from)
        .arg(to)
        .status()
        .map_err(|e| format!("cannot run objcopy (binutils) to strip the FMU binaries: {e}"))?;
    if !status.success() {
        return Err(format!(
            "objcopy --strip-debug {} failed ({status})",
            from.display()
        ));
    }
    Ok(())
}
