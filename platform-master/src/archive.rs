//! An FMU archive as a master meets it: the binary of this platform written out to be loaded,
//! and the GUID or instantiation token its description declares.

use crate::platform;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The FMI version of an archive.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fmi {
    V2,
    V3,
}

/// What the master takes from an archive.
pub struct Unpacked {
    /// The binary, written to a folder of this process.
    pub library: PathBuf,
    /// `guid` (FMI 2.0) or `instantiationToken` (FMI 3.0) of modelDescription.xml.
    pub token: String,
}

fn entry(zip: &mut zip::ZipArchive<std::fs::File>, name: &str) -> Result<Vec<u8>, String> {
    let mut file = zip
        .by_name(name)
        .map_err(|e| format!("the archive has no {name}: {e}"))?;
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read {name}: {e}"))?;
    Ok(bytes)
}

/// The value of attribute `name` of the first element that carries it.
pub fn attribute(xml: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let start = xml.find(&key)? + key.len();
    let len = xml[start..].find('"')?;
    Some(xml[start..start + len].to_owned())
}

/// Writes this platform's binary of the FMU `archive` (model identifier `id`) into `work_dir`.
pub fn unpack(archive: &Path, id: &str, fmi: Fmi, work_dir: &Path) -> Result<Unpacked, String> {
    let folder = match fmi {
        Fmi::V2 => platform::FMI2_FOLDER,
        Fmi::V3 => platform::FMI3_FOLDER,
    }
    .ok_or_else(|| format!("{fmi:?} names no platform folder for {}", platform::name()))?;
    let file = std::fs::File::open(archive)
        .map_err(|e| format!("cannot open {}: {e}", archive.display()))?;
    let mut zip = zip::ZipArchive::new(file)
        .map_err(|e| format!("{} is not a zip archive: {e}", archive.display()))?;
    let xml = String::from_utf8(entry(&mut zip, "modelDescription.xml")?)
        .map_err(|_| "modelDescription.xml is not UTF-8".to_owned())?;
    let key = match fmi {
        Fmi::V2 => "guid",
        Fmi::V3 => "instantiationToken",
    };
    let token = attribute(&xml, key).ok_or_else(|| format!("modelDescription.xml has no {key}"))?;
    let name = format!("binaries/{folder}/{id}.{}", platform::LIBRARY_EXTENSION);
    let bytes = entry(&mut zip, &name)?;
    std::fs::create_dir_all(work_dir)
        .map_err(|e| format!("cannot create {}: {e}", work_dir.display()))?;
    let library = work_dir.join(format!("{id}.{}", platform::LIBRARY_EXTENSION));
    std::fs::write(&library, bytes)
        .map_err(|e| format!("cannot write {}: {e}", library.display()))?;
    Ok(Unpacked { library, token })
}

#[cfg(test)]
mod tests {
    use super::attribute;

    #[test]
    fn reads_the_first_value_of_an_attribute() {
        let xml = r#"<fmiModelDescription fmiVersion="2.0" guid="{abc-1}" x="2"><A guid="no"/>"#;
        assert_eq!(attribute(xml, "guid").as_deref(), Some("{abc-1}"));
        assert_eq!(attribute(xml, "fmiVersion").as_deref(), Some("2.0"));
        assert_eq!(attribute(xml, "instantiationToken"), None);
    }
}
