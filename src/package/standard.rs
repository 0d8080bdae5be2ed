//! The FMI version an archive is packaged for, and what follows from it: the cdylib crate, the
//! exported symbols' prefix, the build folder and the description it carries.

use super::paths::target_dir;
use fmi2_slave::FmuInfo;
use std::path::PathBuf;

/// The FMI version an archive is packaged for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

impl Standard {
    /// The cdylib crate of an FMU is `<crate>-<suffix>`.
    pub(super) fn cdylib_suffix(self) -> &'static str {
        match self {
            Standard::Fmi2 => "cdylib",
            Standard::Fmi3 => "cdylib3",
        }
    }

    /// The prefix of the symbols the binary exports.
    pub(super) fn exports(self) -> &'static str {
        match self {
            Standard::Fmi2 => "fmi2",
            Standard::Fmi3 => "fmi3",
        }
    }

    /// The cargo target folder of this standard's binaries: one each, so that neither build
    /// ever rebuilds the other's (their linker flags and fmi-sys features differ).
    pub(super) fn build_dir(self) -> Result<PathBuf, String> {
        Ok(match self {
            Standard::Fmi2 => target_dir()?.join("fmu-build"),
            Standard::Fmi3 => target_dir()?.join("fmu-build3"),
        })
    }

    /// The FMU's modelDescription.xml and the GUID or token in it.
    pub(super) fn description(self, info: &FmuInfo) -> Result<(String, String), String> {
        match self {
            Standard::Fmi2 => Ok((info.xml.clone(), info.guid.clone())),
            Standard::Fmi3 => {
                let md = &info.description;
                let xml = md.to_fmi3_xml().map_err(|e| e.to_string())?;
                let token = md.instantiation_token().map_err(|e| e.to_string())?;
                Ok((xml, token))
            }
        }
    }

    /// What `documentation/index.html` says the archive is, and what identifies its build.
    pub(super) fn identity(self) -> (&'static str, &'static str) {
        match self {
            Standard::Fmi2 => ("FMI 2.0", "GUID"),
            Standard::Fmi3 => ("FMI 3.0", "instantiationToken"),
        }
    }
}
