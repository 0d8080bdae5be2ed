//! Building the FMU cdylibs and writing reproducible .fmu archives.
//!
//! An archive holds `modelDescription.xml` (rendered from the FMU crate's own declaration, the
//! one its binary checks its GUID against), `binaries/linux64/<modelIdentifier>.so` and
//! `documentation/index.html`. Entries are written in a fixed order with a fixed timestamp and
//! permissions, so the same binary always gives a byte-identical archive.

pub mod archive;
pub mod binaries;
pub mod docs;
pub mod paths;
pub mod ssp;

pub use paths::{target_dir, workspace_root};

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

    /// The cargo package of the FMU's shared library, for `cargo build -p`.
    pub fn cdylib_package(&self) -> String {
        format!("{}-cdylib", self.crate_name)
    }

    /// The shared library's file name as cargo writes it (`lib<crate>_cdylib.so`).
    pub fn cdylib_file(&self) -> String {
        format!("lib{}.so", self.cdylib_package().replace('-', "_"))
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

/// Where packaged archives go by default.
pub fn default_fmu_dir() -> PathBuf {
    target_dir().join("fmu")
}

/// Where `spec`'s archive is packaged by default.
pub fn default_fmu_path(spec: &FmuSpec) -> PathBuf {
    default_fmu_dir().join(spec.archive_name())
}

/// Builds the FMU cdylibs in release mode in their own target folder, for glibc 2.17 and with
/// only the FMI functions exported ([`binaries`]), and returns the folder that holds the copies
/// stripped of debug info (the unstripped ones stay in the cargo output for debugging).
pub fn build_binaries(specs: &[&FmuSpec]) -> Result<PathBuf, String> {
    let build_dir = target_dir().join("fmu-build");
    let packages: Vec<String> = specs.iter().map(|s| s.cdylib_package()).collect();
    let unstripped = binaries::zigbuild(&build_dir, &packages)?;
    let stripped = build_dir.join("stripped");
    std::fs::create_dir_all(&stripped)
        .map_err(|e| format!("cannot create {}: {e}", stripped.display()))?;
    for s in specs {
        binaries::strip_debug(
            &unstripped.join(s.cdylib_file()),
            &stripped.join(s.cdylib_file()),
        )?;
    }
    Ok(stripped)
}

/// Writes one .fmu archive from the cdylib at `so_path`.
pub fn write_fmu(spec: &FmuSpec, so_path: &Path, out: &Path) -> Result<(), String> {
    let so =
        std::fs::read(so_path).map_err(|e| format!("cannot read {}: {e}", so_path.display()))?;
    let id = spec.model_identifier();
    let doc = docs::index_html(
        &(spec.info)().description,
        &(spec.info)().guid,
        spec.documentation_html,
    );
    let entry = |name: String, bytes, mode| archive::Entry {
        name,
        bytes,
        mode,
        compress: true,
    };
    archive::write(
        out,
        &[
            entry(
                "modelDescription.xml".into(),
                (spec.info)().xml.as_bytes(),
                0o644,
            ),
            entry(format!("binaries/linux64/{id}.so"), &so, 0o755),
            entry("documentation/index.html".into(), doc.as_bytes(), 0o644),
        ],
    )
}

/// Builds and packages every FMU into `out_dir`, then the closed loop of both as
/// [`ssp::SSP_FILE`]; returns the archive paths.
pub fn package_all(out_dir: &Path) -> Result<Vec<PathBuf>, String> {
    let bin_dir = build_binaries(&FMUS)?;
    let mut written = Vec::new();
    for spec in FMUS {
        let so = bin_dir.join(spec.cdylib_file());
        let out = out_dir.join(spec.archive_name());
        write_fmu(spec, &so, &out)?;
        written.push(out);
    }
    let ssp = out_dir.join(ssp::SSP_FILE);
    ssp::write_ssp(out_dir, &ssp)?;
    written.push(ssp);
    Ok(written)
}
