//! Building the FMU cdylibs and writing reproducible .fmu archives.
//!
//! An archive holds `modelDescription.xml` (rendered from the FMU crate's own declaration, the
//! one its binary checks its GUID against), `binaries/linux64/<modelIdentifier>.so` and
//! `documentation/index.html`. Entries are written in a fixed order with a fixed timestamp and
//! permissions, so the same binary always gives a byte-identical archive.

use fmi2_slave::FmuInfo;
use std::path::{Path, PathBuf};
use std::process::Command;

/// What the packager needs to know of one FMU crate.
pub struct FmuSpec {
    /// Cargo package name, for `cargo build -p`.
    pub package: &'static str,
    /// The cdylib's file stem as cargo writes it (`lib<name>.so`).
    pub lib_name: &'static str,
    pub info: &'static FmuInfo,
    /// The hand-written part of `documentation/index.html`.
    pub documentation_html: &'static str,
}

impl FmuSpec {
    pub fn model_identifier(&self) -> &'static str {
        self.info.description.model_identifier
    }
}

/// Every FMU of the project.
pub fn fmus() -> Vec<FmuSpec> {
    vec![
        FmuSpec {
            package: "lugre-mover-fmu",
            lib_name: "lugre_mover",
            info: fmu_plant::fmu_info(),
            documentation_html: fmu_plant::DOCUMENTATION_HTML,
        },
        FmuSpec {
            package: "adaptive-controller-fmu",
            lib_name: "adaptive_controller",
            info: fmu_controller::fmu_info(),
            documentation_html: fmu_controller::DOCUMENTATION_HTML,
        },
    ]
}

/// The workspace this binary was built from.
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The cargo target folder of the workspace.
pub fn target_dir() -> PathBuf {
    PathBuf::from(env!("LUGRE_TARGET_DIR"))
}

/// Where packaged archives go by default.
pub fn default_fmu_dir() -> PathBuf {
    target_dir().join("fmu")
}

/// Builds the FMU cdylibs in release mode in their own target folder and returns the folder
/// that holds them.
pub fn build_binaries(specs: &[FmuSpec]) -> Result<PathBuf, String> {
    let build_dir = target_dir().join("fmu-build");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(workspace_root())
        .args(["build", "--release", "--lib", "--locked"])
        .env("CARGO_TARGET_DIR", &build_dir)
        // A cdylib must not inherit flags meant for the outer build (coverage, sanitizers).
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS");
    for s in specs {
        cmd.args(["-p", s.package]);
    }
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run cargo to build the FMU binaries: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build of the FMU binaries failed ({status})"));
    }
    Ok(build_dir.join("release"))
}

/// Writes one .fmu archive from the cdylib at `so_path`.
pub fn write_fmu(spec: &FmuSpec, so_path: &Path, out: &Path) -> Result<(), String> {
    let so =
        std::fs::read(so_path).map_err(|e| format!("cannot read {}: {e}", so_path.display()))?;
    let id = spec.model_identifier();
    let doc = crate::docs::index_html(
        &spec.info.description,
        &spec.info.guid,
        spec.documentation_html,
    );
    let entry = |name: String, bytes, mode| crate::archive::Entry {
        name,
        bytes,
        mode,
        compress: true,
    };
    crate::archive::write(
        out,
        &[
            entry(
                "modelDescription.xml".into(),
                spec.info.xml.as_bytes(),
                0o644,
            ),
            entry(format!("binaries/linux64/{id}.so"), &so, 0o755),
            entry("documentation/index.html".into(), doc.as_bytes(), 0o644),
        ],
    )
}

/// Builds and packages every FMU into `out_dir`, then the closed loop of both as
/// [`crate::ssp::SSP_FILE`]; returns the archive paths.
pub fn package_all(out_dir: &Path) -> Result<Vec<PathBuf>, String> {
    let specs = fmus();
    let bin_dir = build_binaries(&specs)?;
    let mut written = Vec::new();
    for spec in &specs {
        let so = bin_dir.join(format!("lib{}.so", spec.lib_name));
        let out = out_dir.join(format!("{}.fmu", spec.model_identifier()));
        write_fmu(spec, &so, &out)?;
        written.push(out);
    }
    let ssp = out_dir.join(crate::ssp::SSP_FILE);
    crate::ssp::write_ssp(out_dir, &ssp)?;
    written.push(ssp);
    Ok(written)
}
