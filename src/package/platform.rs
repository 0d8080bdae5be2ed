//! The platforms the archives carry binaries for, and what each is called in each standard.

use super::Standard;

/// A platform of the archives' binaries.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Platform {
    /// x86-64 Linux, glibc 2.17 or later: built with the toolchain of the build itself.
    Linux64,
    /// x86-64 Windows: cross-built with `-Zbuild-std` and mingw-w64 (src/package/cross.rs).
    Win64,
    /// aarch64 Linux, glibc 2.17 or later: cross-built with `-Zbuild-std` and zig. FMI 2.0
    /// names no platform folder for it (its list is win32, win64, linux32, linux64, darwin32,
    /// darwin64), and a binary of another architecture in `binaries/linux64/` would break the
    /// importers that load `linux64` on x86-64: so aarch64 is in the FMI 3.0 archives only.
    Aarch64Linux,
}

impl Platform {
    pub const ALL: [Platform; 3] = [Platform::Linux64, Platform::Win64, Platform::Aarch64Linux];

    /// The Rust target the binaries are built for.
    pub fn rust_target(self) -> &'static str {
        match self {
            Platform::Linux64 => "x86_64-unknown-linux-gnu",
            Platform::Win64 => "x86_64-pc-windows-gnu",
            Platform::Aarch64Linux => "aarch64-unknown-linux-gnu",
        }
    }

    /// The folder under `binaries/` in an archive of `standard`, if the standard has one.
    pub fn folder(self, standard: Standard) -> Option<&'static str> {
        match (standard, self) {
            (Standard::Fmi2, Platform::Linux64) => Some("linux64"),
            (Standard::Fmi2, Platform::Win64) => Some("win64"),
            (Standard::Fmi2, Platform::Aarch64Linux) => None,
            (Standard::Fmi3, Platform::Linux64) => Some("x86_64-linux"),
            (Standard::Fmi3, Platform::Win64) => Some("x86_64-windows"),
            (Standard::Fmi3, Platform::Aarch64Linux) => Some("aarch64-linux"),
        }
    }

    /// The FMI 3.0 name, which the logs, the bundle and the traces use for all standards.
    pub fn name(self) -> &'static str {
        self.folder(Standard::Fmi3)
            .expect("FMI 3.0 names every platform")
    }

    /// The extension of a shared library.
    pub fn extension(self) -> &'static str {
        match self {
            Platform::Win64 => "dll",
            Platform::Linux64 | Platform::Aarch64Linux => "so",
        }
    }

    /// The file cargo writes for the cdylib `package` (`lib<p>.so`, `<p>.dll`).
    pub fn library_file(self, package: &str) -> String {
        let stem = package.replace('-', "_");
        match self {
            Platform::Win64 => format!("{stem}.dll"),
            Platform::Linux64 | Platform::Aarch64Linux => format!("lib{stem}.so"),
        }
    }

    /// `binaries/<folder>/<id>.<ext>`, if `standard` has a folder for the platform.
    pub fn binary_entry(self, standard: Standard, model_identifier: &str) -> Option<String> {
        self.folder(standard)
            .map(|f| format!("binaries/{f}/{model_identifier}.{}", self.extension()))
    }

    /// The standards whose archives carry this platform.
    pub fn standards(self) -> &'static [Standard] {
        match self {
            Platform::Linux64 | Platform::Win64 => &[Standard::Fmi2, Standard::Fmi3],
            Platform::Aarch64Linux => &[Standard::Fmi3],
        }
    }

    /// How the project runs the binaries of this platform (documentation/index.html).
    pub fn tested_with(self) -> &'static str {
        match self {
            Platform::Linux64 => {
                "run natively by the project's masters, fmpy, fmusim and the other importers"
            }
            Platform::Win64 => {
                "cross-built with mingw-w64; run under wine 10 by the project's platform master, \
                 every case in both interfaces, bit-identical to x86-64 Linux"
            }
            Platform::Aarch64Linux => {
                "cross-built with zig for glibc 2.17; run under qemu-aarch64 by the project's \
                 platform master, every case in both interfaces, bit-identical to x86-64 Linux"
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folders_are_the_standards_names() {
        let e = |p: Platform, s| p.binary_entry(s, "M");
        assert_eq!(
            e(Platform::Linux64, Standard::Fmi2).unwrap(),
            "binaries/linux64/M.so"
        );
        assert_eq!(
            e(Platform::Win64, Standard::Fmi2).unwrap(),
            "binaries/win64/M.dll"
        );
        assert_eq!(e(Platform::Aarch64Linux, Standard::Fmi2), None);
        assert_eq!(
            e(Platform::Linux64, Standard::Fmi3).unwrap(),
            "binaries/x86_64-linux/M.so"
        );
        assert_eq!(
            e(Platform::Win64, Standard::Fmi3).unwrap(),
            "binaries/x86_64-windows/M.dll"
        );
        assert_eq!(
            e(Platform::Aarch64Linux, Standard::Fmi3).unwrap(),
            "binaries/aarch64-linux/M.so"
        );
        assert_eq!(
            Platform::Win64.library_file("fmu-plant-cdylib"),
            "fmu_plant_cdylib.dll"
        );
        for p in Platform::ALL {
            for s in p.standards() {
                assert!(p.folder(*s).is_some());
            }
        }
    }
}
