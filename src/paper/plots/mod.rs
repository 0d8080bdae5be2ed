//! The paper's Figs 5-12 redrawn from the co-simulated traces, as PNG files (plotters' bitmap
//! backend).
//!
//! Text goes through plotters' `ab_glyph` feature with a TrueType font read at run time from
//! Debian's fonts-dejavu-core, so the binary needs no fontconfig or freetype library. Traces are
//! decimated to two points (min and max) per pixel column before drawing: 30 001 points per case
//! become about 2 000, and no spike narrower than a pixel disappears.
//!
//! - [`figures`]: what each figure shows, from the traces;
//! - [`series`]: the lines, panels and figures drawn, decimation and axis ranges;
//! - [`draw`]: the rendering with plotters;
//! - [`font`]: the font file every text is drawn with.

mod draw;
mod figures;
mod font;
mod series;

use crate::paper::results::CaseResult;
use std::path::{Path, PathBuf};

pub use draw::pieces;
pub use figures::FIGURES;
pub use font::{FONT_PACKAGE, FONT_PATH};
pub use series::decimate;

/// Writes Figs 5-12 (see [`FIGURES`]) into `out`; returns the files written.
pub fn write_figures(out: &Path, results: &[CaseResult]) -> Result<Vec<PathBuf>, String> {
    if results.is_empty() {
        return Err("no results to plot".into());
    }
    font::load_font()?;
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    figures::all(results)
        .iter()
        .map(|f| draw::render(out, f))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::testdata;
    use draw::{TITLE_HEIGHT, WIDTH};

    /// Width and height from a PNG's signature and IHDR chunk, if it is one.
    fn png_size(bytes: &[u8]) -> Option<(u32, u32)> {
        let signature = b"\x89PNG\r\n\x1a\n";
        if bytes.len() < 33 || &bytes[..8] != signature || &bytes[12..16] != b"IHDR" {
            return None;
        }
        let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
        Some((be(16), be(20)))
    }

    #[test]
    fn write_figures_writes_every_figure_as_png() {
        if !Path::new(FONT_PATH).exists() {
            println!("skipped: {FONT_PATH} is missing (install {FONT_PACKAGE})");
            return;
        }
        let results: Vec<CaseResult> = (1..=5)
            .map(|c| testdata::result(c, 0.3 / f64::from(c * c), 0.01, 3.0))
            .collect();
        let out = std::env::temp_dir().join(format!("lugre-plots-{}", std::process::id()));
        let files = write_figures(&out, &results).expect("figures");
        assert_eq!(files.len(), FIGURES.len());
        for (file, (name, _)) in files.iter().zip(FIGURES) {
            assert_eq!(file.file_name().and_then(|n| n.to_str()), Some(name));
            let bytes = std::fs::read(file).expect("written");
            let (w, h) = png_size(&bytes).unwrap_or_else(|| panic!("{name} is not a PNG"));
            assert_eq!(w, WIDTH);
            assert!(h > TITLE_HEIGHT, "{name}: {h} px high");
            assert!(bytes.ends_with(b"IEND\xaeB`\x82"), "{name} is truncated");
        }
        std::fs::remove_dir_all(&out).expect("clean up");
    }
}
