//! The platform this master was built for: the archive folder of its binaries in each standard
//! and the extension of a shared library on it.

/// `binaries/<folder>/` of an FMI 2.0 archive on this platform (FMI 2.0 names no aarch64
/// platform: the archives carry aarch64 in FMI 3.0 only).
pub const FMI2_FOLDER: Option<&str> = if cfg!(all(windows, target_arch = "x86_64")) {
    Some("win64")
} else if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
    Some("linux64")
} else {
    None
};

/// `binaries/<folder>/` of an FMI 3.0 archive on this platform.
pub const FMI3_FOLDER: Option<&str> = if cfg!(all(windows, target_arch = "x86_64")) {
    Some("x86_64-windows")
} else if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
    Some("x86_64-linux")
} else if cfg!(all(target_os = "linux", target_arch = "aarch64")) {
    Some("aarch64-linux")
} else {
    None
};

/// The extension of a shared library here.
pub const LIBRARY_EXTENSION: &str = if cfg!(windows) { "dll" } else { "so" };

/// The platform's name as the FMI 3.0 standard spells it (the traces' file names use it).
pub fn name() -> &'static str {
    FMI3_FOLDER.unwrap_or("unknown")
}
