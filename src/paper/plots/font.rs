//! The font of every figure's text: DejaVu Sans, read at run time and registered with plotters.

use plotters::style::{FontStyle, register_font};
use std::path::Path;
use std::sync::OnceLock;

/// The font every figure's text is drawn with.
pub const FONT_PATH: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
/// The Debian package that installs [`FONT_PATH`].
pub const FONT_PACKAGE: &str = "fonts-dejavu-core";

/// Registers DejaVu Sans as plotters' "sans-serif", once per process.
pub(super) fn load_font() -> Result<(), String> {
    static LOADED: OnceLock<Result<(), String>> = OnceLock::new();
    LOADED
        .get_or_init(|| {
            register_font(
                "sans-serif",
                FontStyle::Normal,
                read_font(Path::new(FONT_PATH))?,
            )
            .map_err(|_| format!("{FONT_PATH} is not a TrueType font plotters can read"))
        })
        .clone()
}

/// The bytes of the font file at `path`, for the life of the process.
fn read_font(path: &Path) -> Result<&'static [u8], String> {
    let bytes = std::fs::read(path).map_err(|e| {
        format!(
            "cannot read the plot font {} ({e}): install the Debian package {FONT_PACKAGE} \
             (scripts/setup.sh does)",
            path.display()
        )
    })?;
    // plotters keeps a registered font for the life of the process and wants it 'static: this
    // one buffer (about 750 kB, read once) is deliberately leaked.
    Ok(Box::leak(bytes.into_boxed_slice()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_font_names_the_package_to_install() {
        let e = read_font(Path::new("/nonexistent/DejaVuSans.ttf")).unwrap_err();
        assert!(
            e.contains("fonts-dejavu-core") && e.contains("/nonexistent/DejaVuSans.ttf"),
            "{e}"
        );
    }
}
