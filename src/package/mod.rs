//! Building the FMU cdylibs and writing reproducible .fmu archives.
//!
//! An archive holds `modelDescription.xml` (rendered from the FMU crate's own declaration, the
//! one its binary checks its GUID or instantiation token against), the binary and
//! `documentation/index.html`. Entries are written in a fixed order with a fixed timestamp and
//! permissions, so the same binary always gives a byte-identical archive. Each FMU is packaged
//! twice from the same declaration and model: as FMI 2.0 (`<dir>/<id>.fmu`, binaries of the
//! `<crate>-cdylib` crate) and as FMI 3.0 (`<dir>/3.0/<id>.fmu`, binaries of `<crate>-cdylib3`),
//! each with the binary of every [`Platform`] its standard names: x86-64 Linux
//! (`binaries/linux64/<id>.so`, `binaries/x86_64-linux/`), x86-64 Windows (`binaries/win64/<id>.dll`,
//! `binaries/x86_64-windows/`) and, in FMI 3.0 only, aarch64 Linux (`binaries/aarch64-linux/`).

pub mod archive;
pub mod binaries;
pub mod cross;
pub mod docs;
pub mod paths;
pub mod platform;
pub mod ssp;
mod standard;

pub use platform::Platform;

pub use paths::{choose_workspace, target_dir, workspace_root};
pub use standard::Standard;

use fmi2_slave::FmuInfo;
use std::path::{Path, PathBuf};

/// What the packager needs to know of one FMU crate. Every name is derived from two: the model
/// crate's name and the model identifier its description declares.
pub struct FmuSpec {
    /// The model crate (`fmu-plant`); its C symbols are in `<crate_name>-cdylib`.
    pub crate_name: &'static str,
    pub info: fn() -> &'static FmuInfo,
    /// The hand-written part of `documentation/index.html`.
    pub documentation_html: &'static str,
}

impl FmuSpec {
    pub fn model_identifier(&self) -> &'static str {
        (self.info)().description.model_identifier
    }

    /// The cargo package of the FMU's shared library for `standard`, for `cargo build -p`.
    pub fn cdylib_package(&self, standard: Standard) -> String {
        format!("{}-{}", self.crate_name, standard.cdylib_suffix())
    }

    /// The shared library's file name as cargo writes it (`lib<crate>_cdylib.so`).
    pub fn cdylib_file(&self, standard: Standard) -> String {
        format!("lib{}.so", self.cdylib_package(standard).replace('-', "_"))
    }

    /// The archive's file name, `<modelIdentifier>.fmu`.
    pub fn archive_name(&self) -> String {
        format!("{}.fmu", self.model_identifier())
    }
}

/// The plant FMU, LuGreMover.
pub const PLANT: FmuSpec = FmuSpec {
    crate_name: fmu_plant::CRATE_NAME,
    info: fmu_plant::fmu_info,
    documentation_html: fmu_plant::DOCUMENTATION_HTML,
};

/// The controller FMU, AdaptiveController.
pub const CONTROLLER: FmuSpec = FmuSpec {
    crate_name: fmu_controller::CRATE_NAME,
    info: fmu_controller::fmu_info,
    documentation_html: fmu_controller::DOCUMENTATION_HTML,
};

/// Every FMU of the project.
pub const FMUS: [&FmuSpec; 2] = [&PLANT, &CONTROLLER];

/// Where the FMI 3.0 archives go, inside the folder of the FMI 2.0 ones.
pub fn fmi3_dir(fmu_dir: &Path) -> PathBuf {
    fmu_dir.join("3.0")
}

/// Where packaged archives go by default: `target/fmu` of the current directory.
pub fn default_fmu_dir() -> PathBuf {
    PathBuf::from(DEFAULT_FMU_DIR)
}

/// [`default_fmu_dir`] as `--help` says it.
pub const DEFAULT_FMU_DIR: &str = "target/fmu";

/// Where `spec`'s archive is packaged by default.
pub fn default_fmu_path(spec: &FmuSpec) -> PathBuf {
    default_fmu_dir().join(spec.archive_name())
}

/// Builds the FMU cdylibs of `standard` in release mode in their own target folder, for glibc
/// 2.17 and with only the FMI functions exported ([`binaries`]), and returns the folder that
/// holds the copies stripped of debug info (the unstripped ones stay in the cargo output for
/// debugging).
pub fn build_binaries(specs: &[&FmuSpec], standard: Standard) -> Result<PathBuf, String> {
    let build_dir = standard.build_dir()?;
    let packages: Vec<String> = specs.iter().map(|s| s.cdylib_package(standard)).collect();
    let unstripped = binaries::zigbuild(&build_dir, &packages, standard.exports())?;
    let stripped = build_dir.join("stripped");
    std::fs::create_dir_all(&stripped)
        .map_err(|e| format!("cannot create {}: {e}", stripped.display()))?;
    for s in specs {
        binaries::strip_debug(
            &unstripped.join(s.cdylib_file(standard)),
            &stripped.join(s.cdylib_file(standard)),
        )?;
    }
    Ok(stripped)
}

/// Builds the cdylibs of both standards for the cross-built `platform` ([`cross`]) and
/// returns the folder of their stripped copies (named as cargo names them).
pub fn build_cross_binaries(specs: &[&FmuSpec], platform: Platform) -> Result<PathBuf, String> {
    let packages: Vec<String> = platform
        .standards()
        .iter()
        .flat_map(|&standard| specs.iter().map(move |s| s.cdylib_package(standard)))
        .collect();
    let start = std::time::Instant::now();
    let unstripped = cross::build(platform, cross::Output::Libraries(&packages))?;
    // What the cross builds cost, for the CI log (a figure, never judged).
    eprintln!(
        "package: {} binaries built in {:.0} s",
        platform.name(),
        start.elapsed().as_secs_f64()
    );
    let stripped = cross::build_dir()?.join("stripped").join(platform.name());
    std::fs::create_dir_all(&stripped)
        .map_err(|e| format!("cannot create {}: {e}", stripped.display()))?;
    for p in &packages {
        let file = platform.library_file(p);
        cross::strip(platform, &unstripped.join(&file), &stripped.join(&file))?;
    }
    Ok(stripped)
}

/// Platforms left out of a `package` run, each with the reason.
pub type LeftOut = Vec<(Platform, String)>;

/// The platforms built besides x86-64 Linux, and those left out with the reason (a cross
/// toolchain missing). Under `CI=true` a missing toolchain is an error: CI builds them all.
pub fn cross_platforms() -> Result<(Vec<Platform>, LeftOut), String> {
    // Outside a checkout every build fails for that reason, not for a missing toolchain.
    workspace_root()?;
    let (mut built, mut left_out) = (Vec::new(), Vec::new());
    for p in Platform::ALL
        .into_iter()
        .filter(|p| *p != Platform::Linux64)
    {
        match cross::missing_tools(p) {
            None => built.push(p),
            Some(why) => left_out.push((p, why)),
        }
    }
    if !left_out.is_empty() && std::env::var("CI").as_deref() == Ok("true") {
        return Err(format!(
            "CI=true and the cross toolchains are missing ({}): run scripts/setup.sh",
            describe_left_out(&left_out)
        ));
    }
    Ok((built, left_out))
}

fn describe_left_out(left_out: &[(Platform, String)]) -> String {
    left_out
        .iter()
        .map(|(p, why)| format!("{}: {why}", p.name()))
        .collect::<Vec<_>>()
        .join("; ")
}

/// Writes one .fmu archive of `standard` with the binaries `binaries` (platform, path of its
/// cdylib), in the order given.
pub fn write_fmu(
    spec: &FmuSpec,
    standard: Standard,
    binaries: &[(Platform, PathBuf)],
    out: &Path,
) -> Result<(), String> {
    let id = spec.model_identifier();
    let mut libraries = Vec::new();
    for (platform, path) in binaries {
        let entry = platform
            .binary_entry(standard, id)
            .ok_or_else(|| format!("{:?} names no folder for {}", standard, platform.name()))?;
        let bytes =
            std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        libraries.push((entry, bytes));
    }
    let info = (spec.info)();
    let (xml, guid) = standard.description(info)?;
    let platforms: Vec<Platform> = binaries.iter().map(|b| b.0).collect();
    let doc = docs::index_html(
        &info.description,
        standard.identity(),
        &guid,
        spec.documentation_html,
        &docs::platforms_html(standard, id, &platforms),
    );
    let entry = |name: String, bytes, mode| archive::Entry {
        name,
        bytes,
        mode,
        compress: true,
    };
    let mut entries = vec![entry("modelDescription.xml".into(), xml.as_bytes(), 0o644)];
    for (name, bytes) in &libraries {
        entries.push(entry(name.clone(), bytes, 0o755));
    }
    entries.push(entry(
        "documentation/index.html".into(),
        doc.as_bytes(),
        0o644,
    ));
    archive::write(out, &entries)
}

/// Builds and packages every FMU into `out_dir` (FMI 2.0) and [`fmi3_dir`] of it (FMI 3.0),
/// with the binaries of every platform whose toolchain is here (one line on standard error
/// names those left out, and why), then the closed loop of the FMI 2.0 pair as
/// [`ssp::SSP_FILE`]; returns the archive paths.
pub fn package_all(out_dir: &Path) -> Result<Vec<PathBuf>, String> {
    let (cross, left_out) = cross_platforms()?;
    if !left_out.is_empty() {
        eprintln!(
            "package: left out {}; scripts/setup.sh installs the cross toolchains",
            describe_left_out(&left_out)
        );
    }
    let mut cross_dirs = Vec::new();
    for p in cross {
        cross_dirs.push((p, build_cross_binaries(&FMUS, p)?));
    }
    let mut written = Vec::new();
    for (standard, dir) in [
        (Standard::Fmi2, out_dir.to_path_buf()),
        (Standard::Fmi3, fmi3_dir(out_dir)),
    ] {
        let bin_dir = build_binaries(&FMUS, standard)?;
        std::fs::create_dir_all(&dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        for spec in FMUS {
            let package = spec.cdylib_package(standard);
            let mut binaries = vec![(Platform::Linux64, bin_dir.join(spec.cdylib_file(standard)))];
            for (p, d) in &cross_dirs {
                if p.standards().contains(&standard) {
                    binaries.push((*p, d.join(p.library_file(&package))));
                }
            }
            let out = dir.join(spec.archive_name());
            write_fmu(spec, standard, &binaries, &out)?;
            written.push(out);
        }
    }
    let ssp = out_dir.join(ssp::SSP_FILE);
    ssp::write_ssp(out_dir, &ssp)?;
    written.push(ssp);
    Ok(written)
}
