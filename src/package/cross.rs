//! The Windows and aarch64 Linux binaries, cross-built from the same sources as the x86-64 Linux
//! ones with Debian's own Rust toolchain (`/usr/bin/cargo`, `/usr/bin/rustc` of rustc-web, with
//! the standard library's sources of rust-web-src): no registry here serves rustup's prebuilt
//! standard libraries for other targets, so `-Zbuild-std` builds it from those sources
//! (`RUSTC_BOOTSTRAP=1`, the one unstable flag the build uses).
//!
//! - win64: linked by mingw-w64's gcc through a wrapper that keeps only the FMI functions in
//!   rustc's export list of the DLL (the `.def` file names every `#[no_mangle]` symbol of the
//!   crate graph, fmi-sys's `callback_log` among them: the version script of the ELF builds has
//!   no say in a PE export table); stripped with mingw's objcopy `--strip-all` (the export table
//!   stays).
//! - aarch64-linux: cargo-zigbuild for glibc 2.17, as the x86-64 binaries, with the same version
//!   script; stripped with the cross binutils' objcopy `--strip-debug`.
//!
//! Each platform's binaries of both standards are built by one cargo run in one target folder
//! (`<target>/fmu-cross`) with one set of flags, so that the standard library is built once per
//! platform and a second build (the platform master) reuses it.

use super::binaries::{self, ZigBuild};
use super::platform::Platform;
use std::path::{Path, PathBuf};
use std::process::Command;

const DEBIAN_CARGO: &str = "/usr/bin/cargo";
const DEBIAN_RUSTC: &str = "/usr/bin/rustc";
const STD_SOURCES: &str = "/usr/lib/rustlib/src/rust/library/std";
const BUILD_STD: &str = "-Zbuild-std=std,panic_abort";

/// Why the cross binaries of a platform cannot be built here (a tool is missing), or `None`.
pub fn missing_tools(platform: Platform) -> Option<String> {
    let mut missing = Vec::new();
    for (path, package) in [
        (DEBIAN_CARGO, "cargo-web"),
        (DEBIAN_RUSTC, "rustc-web"),
        (STD_SOURCES, "rust-web-src"),
    ] {
        if !Path::new(path).exists() {
            missing.push(package);
        }
    }
    let tools: &[(&str, &str)] = match platform {
        Platform::Linux64 => &[],
        Platform::Win64 => &[
            ("x86_64-w64-mingw32-gcc", "gcc-mingw-w64-x86-64-posix"),
            ("x86_64-w64-mingw32-objcopy", "binutils-mingw-w64-x86-64"),
        ],
        Platform::Aarch64Linux => &[("aarch64-linux-gnu-objcopy", "binutils-aarch64-linux-gnu")],
    };
    for (tool, package) in tools {
        if !on_path(tool) {
            missing.push(package);
        }
    }
    if platform == Platform::Aarch64Linux && binaries::zigbuild_program().is_none() {
        missing.push("cargo-zigbuild (fmpy-checks/.venv)");
    }
    (!missing.is_empty()).then(|| format!("missing {}", missing.join(", ")))
}

fn on_path(tool: &str) -> bool {
    std::env::var_os("PATH")
        .map(|p| std::env::split_paths(&p).any(|d| d.join(tool).is_file()))
        .unwrap_or(false)
}

/// The target folder of every cross build.
pub fn build_dir() -> Result<PathBuf, String> {
    Ok(super::target_dir()?.join("fmu-cross"))
}

/// clang's own headers for bindgen's parse of the FMI headers against mingw's: without them
/// mingw's `malloc.h` stops at `mm_malloc.h`.
fn clang_include() -> Option<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir("/usr/lib")
        .ok()?
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with("llvm-"))
        .filter_map(|e| std::fs::read_dir(e.path().join("lib/clang")).ok())
        .flatten()
        .filter_map(|e| e.ok())
        .map(|e| e.path().join("include"))
        .filter(|p| p.join("mm_malloc.h").is_file())
        .collect();
    found.sort();
    found.pop()
}

/// The linker wrapper of the Windows DLLs: rustc's `.def` export list (`EXPORTS`, then one
/// `  "symbol"` a line), filtered to the FMI functions, then mingw's gcc. An empty list would
/// make ld export every symbol, which `tests/portable_binaries.rs` would catch.
const MINGW_LINKER: &str = "#!/bin/sh\n\
    # Written by lugre-servo's packager (src/package/cross.rs): keeps only the FMI functions\n\
    # (fmi2*, fmi3*) of the export list rustc hands the linker for a DLL.\n\
    for a; do\n\
    \x20 case $a in\n\
    \x20   -Wl,*.def) def=${a#-Wl,}\n\
    \x20     grep -E '^[^[:space:]]|^[[:space:]]+\"?fmi[23]' \"$def\" >\"$def.fmi\" && mv \"$def.fmi\" \"$def\" || exit 1 ;;\n\
    \x20 esac\n\
    done\n\
    exec x86_64-w64-mingw32-gcc \"$@\"\n";

/// FNV-1a of `text` (a stable name for the linker script's version).
fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// What one cross build makes: the cdylibs of `packages`, or the binary `bin` of `package`.
pub enum Output<'a> {
    Libraries(&'a [String]),
    Binary { package: &'a str, bin: &'a str },
}

/// Builds `output` for `platform` (not [`Platform::Linux64`]); returns cargo's output folder.
pub fn build(platform: Platform, output: Output<'_>) -> Result<PathBuf, String> {
    let dir = build_dir()?;
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let (kind, packages): (Vec<&str>, Vec<String>) = match output {
        Output::Libraries(p) => (vec!["--lib"], p.to_vec()),
        Output::Binary { package, bin } => (vec!["--bin", bin], vec![package.to_owned()]),
    };
    let env = [("RUSTC", DEBIAN_RUSTC), ("RUSTC_BOOTSTRAP", "1")];
    match platform {
        Platform::Linux64 => Err("x86-64 Linux is built by binaries::zigbuild".into()),
        Platform::Aarch64Linux => binaries::zigbuild_with(&ZigBuild {
            target: platform.rust_target(),
            build_dir: &dir,
            packages: &packages,
            exports: "fmi3",
            cargo: Some(Path::new(DEBIAN_CARGO)),
            args: &[BUILD_STD],
            env: &env,
            kind: &kind,
        }),
        Platform::Win64 => {
            let target = platform.rust_target();
            // The script's hash in its name: cargo relinks when the linker changes, not when a
            // script's contents do.
            let linker = dir.join(format!("mingw-linker-{:016x}.sh", fnv1a(MINGW_LINKER)));
            binaries::write_file(&linker, MINGW_LINKER, 0o755)?;
            let include = clang_include().ok_or(
                "no clang include folder with mm_malloc.h under /usr/lib/llvm-*/lib/clang \
                 (libclang-dev)",
            )?;
            let mut flags = vec!["-C".to_owned(), "strip=none".to_owned()];
            flags.extend(binaries::remap_flags()?);
            let mut cmd = Command::new(DEBIAN_CARGO);
            cmd.current_dir(super::paths::workspace_root()?)
                .args([
                    "build",
                    "--release",
                    "--locked",
                    BUILD_STD,
                    "--target",
                    target,
                ])
                .args(&kind)
                .envs(env)
                .env("CARGO_TARGET_DIR", &dir)
                .env("CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER", &linker)
                .env(
                    "BINDGEN_EXTRA_CLANG_ARGS_x86_64_pc_windows_gnu",
                    format!("-I{}", include.display()),
                )
                .env_remove("RUSTFLAGS")
                .env("CARGO_ENCODED_RUSTFLAGS", flags.join("\x1f"));
            for p in &packages {
                cmd.args(["-p", p]);
            }
            let status = cmd
                .status()
                .map_err(|e| format!("cannot run {DEBIAN_CARGO}: {e}"))?;
            if !status.success() {
                return Err(format!(
                    "the {} build of the FMU binaries failed ({status})",
                    platform.name()
                ));
            }
            Ok(dir.join(target).join("release"))
        }
    }
}

/// Strips `from` into `to` with the objcopy of `platform`'s target. objcopy writes a PE file's
/// header with the time of writing unless `SOURCE_DATE_EPOCH` says otherwise: 0, so that the
/// same DLL always gives the same bytes (and the archives stay reproducible).
pub fn strip(platform: Platform, from: &Path, to: &Path) -> Result<(), String> {
    match platform {
        Platform::Linux64 => binaries::strip_debug(from, to),
        Platform::Win64 => binaries::strip_with(
            "x86_64-w64-mingw32-objcopy",
            "--strip-all",
            &[("SOURCE_DATE_EPOCH", "0")],
            from,
            to,
        ),
        Platform::Aarch64Linux => {
            binaries::strip_with("aarch64-linux-gnu-objcopy", "--strip-debug", &[], from, to)
        }
    }
}

/// The platform master's package and binary (platform-master/).
const MASTER_PACKAGE: &str = "lugre-platform-master";
const MASTER_BIN: &str = "platform-master";

/// Cross-builds the platform master for `platform` with the FMU binaries' flags (so the
/// standard library and the FMUs' crates built for them are reused) and copies it to
/// `<out>/<platform>/`; returns its path.
pub fn build_master(platform: Platform, out: &Path) -> Result<PathBuf, String> {
    let dir = build(
        platform,
        Output::Binary {
            package: MASTER_PACKAGE,
            bin: MASTER_BIN,
        },
    )?;
    let file = match platform {
        Platform::Win64 => format!("{MASTER_BIN}.exe"),
        Platform::Linux64 | Platform::Aarch64Linux => MASTER_BIN.to_owned(),
    };
    let dest_dir = out.join(platform.name());
    std::fs::create_dir_all(&dest_dir)
        .map_err(|e| format!("cannot create {}: {e}", dest_dir.display()))?;
    let dest = dest_dir.join(&file);
    std::fs::copy(dir.join(&file), &dest)
        .map_err(|e| format!("cannot copy {file} to {}: {e}", dest.display()))?;
    Ok(dest)
}
