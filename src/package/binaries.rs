//! Building the FMU cdylibs so that they load on any x86-64 Linux with glibc 2.17 or later
//! (manylinux2014), export the FMI functions and nothing else, and carry no debug info.
//!
//! - `cargo zigbuild --target x86_64-unknown-linux-gnu.2.17` links against glibc 2.17's symbol
//!   versions with zig's linker (cargo-zigbuild and ziglang from the Python registry, installed
//!   into `fmpy-checks/.venv` by `scripts/setup.sh`). Without them the build stops with an error
//!   that says so: it never falls back to a build for the host's glibc.
//! - A version script `{ global: fmi2*; local: *; };` (`fmi3*` for the FMI 3.0 binaries) next
//!   to rustc's own hides every other symbol (fmi-sys's `callback_log` among them).
//! - `--remap-path-prefix` ([`remap_flags`]) keeps the build machine's paths out of them.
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
fn cargo_wrapper(target: &str) -> String {
    format!(
        "#!/bin/sh\n\
         # Written by lugre-servo's packager (src/package/binaries.rs).\n\
         unset BINDGEN_EXTRA_CLANG_ARGS_{}\n\
         exec \"$LUGRE_REAL_CARGO\" \"$@\"\n",
        target.replace('-', "_")
    )
}

/// The venv whose `bin/` holds cargo-zigbuild and the python that runs ziglang.
pub fn venv_bin() -> Result<PathBuf, String> {
    Ok(super::paths::workspace_root()?.join("fmpy-checks/.venv/bin"))
}

/// cargo-zigbuild, if installed.
pub fn zigbuild_program() -> Option<PathBuf> {
    Some(venv_bin().ok()?.join("cargo-zigbuild")).filter(|p| p.is_file())
}

pub fn write_file(path: &Path, text: &str, mode: u32) -> Result<(), String> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode))
        .map_err(|e| format!("cannot chmod {}: {e}", path.display()))
}

/// `--remap-path-prefix` flags that replace the checkout's, cargo's registry's and the standard
/// library's source folders in panic locations by fixed names: the binaries then name no path
/// of the machine that built them, and are the same from any checkout.
pub fn remap_flags() -> Result<Vec<String>, String> {
    let mut flags = vec![format!(
        "--remap-path-prefix={}=lugre-servo",
        super::paths::workspace_root()?.display()
    )];
    let cargo_home = std::env::var_os("CARGO_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cargo")));
    if let Some(home) = cargo_home {
        flags.push(format!(
            "--remap-path-prefix={}=cargo",
            home.join("registry/src").display()
        ));
    }
    flags.push("--remap-path-prefix=/usr/lib/rustlib/src/rust=rust".into());
    Ok(flags)
}

/// One run of cargo-zigbuild.
pub struct ZigBuild<'a> {
    /// The Rust target, without the glibc suffix.
    pub target: &'a str,
    pub build_dir: &'a Path,
    /// `-p` packages.
    pub packages: &'a [String],
    /// The symbols exported start with this ("fmi2", "fmi3").
    pub exports: &'a str,
    /// The cargo that cargo-zigbuild runs; `None`: the one running this build.
    pub cargo: Option<&'a Path>,
    /// Further arguments (`-Zbuild-std=...`) and environment (RUSTC, RUSTC_BOOTSTRAP).
    pub args: &'a [&'a str],
    pub env: &'a [(&'a str, &'a str)],
    /// `--lib` or `--bin <name>`.
    pub kind: &'a [&'a str],
}

/// Runs cargo-zigbuild as `build` says for glibc [`GLIBC`]; returns the folder of the
/// unstripped output.
pub fn zigbuild_with(build: &ZigBuild<'_>) -> Result<PathBuf, String> {
    let bin = venv_bin()?;
    let zigbuild = zigbuild_program().ok_or_else(|| {
        format!(
            "{} not found: the FMU binaries are linked for glibc {GLIBC} with cargo-zigbuild and \
             zig (PyPI packages cargo-zigbuild and ziglang); run scripts/setup.sh to install them",
            bin.join("cargo-zigbuild").display()
        )
    })?;
    let build_dir = build.build_dir;
    std::fs::create_dir_all(build_dir)
        .map_err(|e| format!("cannot create {}: {e}", build_dir.display()))?;
    let exports = build.exports;
    let map = build_dir.join(format!("{exports}-exports.map"));
    write_file(&map, &version_script(exports), 0o644)?;
    let wrapper = build_dir.join(format!("cargo-for-zigbuild-{}.sh", build.target));
    write_file(&wrapper, &cargo_wrapper(build.target), 0o755)?;
    let cargo = match build.cargo {
        Some(c) => c.as_os_str().to_owned(),
        None => std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()),
    };
    let path = std::env::var_os("PATH").unwrap_or_default();
    let path = std::env::join_paths(std::iter::once(bin).chain(std::env::split_paths(&path)))
        .map_err(|e| format!("PATH: {e}"))?;
    let mut flags = vec![
        "-C".to_owned(),
        format!("link-arg=-Wl,--version-script={}", map.display()),
        "-C".to_owned(),
        "strip=none".to_owned(),
    ];
    flags.extend(remap_flags()?);
    let mut cmd = Command::new(&zigbuild);
    cmd.current_dir(super::paths::workspace_root()?)
        .args(["zigbuild", "--release", "--locked"])
        .args(build.kind)
        .arg("--target")
        .arg(format!("{}.{GLIBC}", build.target))
        .args(build.args)
        .env("CARGO_TARGET_DIR", build_dir)
        .env("CARGO", &wrapper)
        .env("LUGRE_REAL_CARGO", cargo)
        // zig runs as `python3 -m ziglang` from the venv.
        .env("PATH", path)
        // A cdylib must not inherit flags meant for the outer build (coverage, sanitizers).
        .env_remove("RUSTFLAGS")
        .env("CARGO_ENCODED_RUSTFLAGS", flags.join("\x1f"));
    for (k, v) in build.env {
        cmd.env(k, v);
    }
    for p in build.packages {
        cmd.args(["-p", p]);
    }
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run {}: {e}", zigbuild.display()))?;
    if !status.success() {
        return Err(format!(
            "cargo zigbuild of the FMU binaries for {} with glibc {GLIBC} failed ({status})",
            build.target
        ));
    }
    Ok(build_dir.join(build.target).join("release"))
}

/// Runs cargo-zigbuild for `packages` into `build_dir` for x86-64 Linux with the toolchain of
/// this build, exporting the symbols that start with `exports` ("fmi2", "fmi3"); returns the
/// folder of the unstripped libraries.
pub fn zigbuild(build_dir: &Path, packages: &[String], exports: &str) -> Result<PathBuf, String> {
    zigbuild_with(&ZigBuild {
        target: TARGET,
        build_dir,
        packages,
        exports,
        cargo: None,
        args: &[],
        env: &[],
        kind: &["--lib"],
    })
}

/// `objcopy --strip-debug` of `from` into `to`.
pub fn strip_debug(from: &Path, to: &Path) -> Result<(), String> {
    strip_with("objcopy", "--strip-debug", &[], from, to)
}

/// `<objcopy> <how> from to` with `env`, with the objcopy of the binary's target.
pub fn strip_with(
    objcopy: &str,
    how: &str,
    env: &[(&str, &str)],
    from: &Path,
    to: &Path,
) -> Result<(), String> {
    let status = Command::new(objcopy)
        .envs(env.iter().copied())
        .arg(how)
        .arg(from)
        .arg(to)
        .status()
        .map_err(|e| format!("cannot run {objcopy} (binutils) to strip the FMU binaries: {e}"))?;
    if !status.success() {
        return Err(format!(
            "{objcopy} {how} {} failed ({status})",
            from.display()
        ));
    }
    Ok(())
}
