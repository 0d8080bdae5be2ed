//! Reproducible zip archives (.fmu, .ssp): entries in the order given, a fixed timestamp and
//! fixed permissions, so the same contents always give byte-identical files.

use std::io::Write;
use std::path::Path;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// One file of an archive.
pub struct Entry<'a> {
    pub name: String,
    pub bytes: &'a [u8],
    /// Unix permission bits.
    pub mode: u32,
    /// Deflated, or stored for what is compressed already (an .fmu inside an .ssp).
    pub compress: bool,
}

/// Writes `entries` as the zip archive `out`, creating its folder.
pub fn write(out: &Path, entries: &[Entry<'_>]) -> Result<(), String> {
    let mut buf = std::io::Cursor::new(Vec::new());
    {
        let mut zip = ZipWriter::new(&mut buf);
        for e in entries {
            let method = if e.compress {
                CompressionMethod::Deflated
            } else {
                CompressionMethod::Stored
            };
            let options = SimpleFileOptions::default()
                .compression_method(method)
                .last_modified_time(DateTime::DEFAULT)
                .unix_permissions(e.mode);
            let name = e.name.as_str();
            zip.start_file(name, options)
                .map_err(|err| format!("zip {name}: {err}"))?;
            zip.write_all(e.bytes)
                .map_err(|err| format!("zip {name}: {err}"))?;
        }
        zip.finish().map_err(|e| format!("zip: {e}"))?;
    }
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    std::fs::write(out, buf.into_inner())
        .map_err(|e| format!("cannot write {}: {e}", out.display()))
}
