//! The binaries inside the packaged archives load on glibc 2.17 and later, export the FMI 2.0
//! functions and nothing else, and are small (no debug info): read from the .fmu files as a user
//! gets them, with the `object` crate.

mod common;

use object::Endianness;
use object::elf::{FileHeader64, SHN_UNDEF, SHT_DYNSYM, STB_GLOBAL, STB_WEAK};
use object::read::elf::{FileHeader, Sym};
use std::io::Read;

/// The FMI 2.0 functions of co-simulation and of the common part: what both FMUs export.
const FMI2_CS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// The rest of the FMI 2.0 set (model exchange): exported by an FMU that declares
/// `<ModelExchange>`, and only by it.
const FMI2_ME: [&str; 10] = [
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

const MAX_BYTES: usize = 2 << 20;

fn binary(model_identifier: &str) -> Vec<u8> {
    let file = std::fs::File::open(common::fmu_path(model_identifier)).expect("archive");
    let mut zip = zip::ZipArchive::new(file).expect("zip");
    let mut entry = zip
        .by_name(&format!("binaries/linux64/{model_identifier}.so"))
        .expect("binary in the archive");
    let mut bytes = Vec::new();
    entry.read_to_end(&mut bytes).expect("read");
    bytes
}

/// (exported symbols, GLIBC versions needed as (major, minor)).
fn dynamic_interface(data: &[u8]) -> (Vec<String>, Vec<(u32, u32)>) {
    let elf = FileHeader64::<Endianness>::parse(data).expect("ELF64");
    let endian = elf.endian().expect("endian");
    let sections = elf.sections(endian, data).expect("sections");
    let dynsyms = sections.symbols(endian, data, SHT_DYNSYM).expect(".dynsym");
    let exports = dynsyms
        .iter()
        .filter(|s| s.st_shndx(endian) != SHN_UNDEF && matches!(s.st_bind(), STB_GLOBAL | STB_WEAK))
        .map(|s| String::from_utf8_lossy(s.name(endian, dynsyms.strings()).unwrap()).into_owned())
        .collect();
    let mut glibc = Vec::new();
    let (mut needs, link) = sections
        .gnu_verneed(endian, data)
        .expect("verneed")
        .expect("a .gnu.version_r section");
    let strings = sections.strings(endian, data, link).expect("strings");
    while let Some((_, mut aux)) = needs.next().expect("verneed entry") {
        while let Some(a) = aux.next().expect("vernaux entry") {
            let name = String::from_utf8_lossy(a.name(endian, strings).unwrap()).into_owned();
            if let Some(v) = name.strip_prefix("GLIBC_") {
                let mut parts = v.split('.').map(|p| p.parse::<u32>().unwrap());
                glibc.push((parts.next().unwrap(), parts.next().unwrap_or(0)));
            }
        }
    }
    (exports, glibc)
}

/// `model_exchange`: whether the archive's description declares `<ModelExchange>`, and so the
/// binary must export exactly the model-exchange functions too.
fn check(model_identifier: &str, model_exchange: bool) {
    let so = binary(model_identifier);
    assert!(
        so.len() <= MAX_BYTES,
        "{model_identifier}.so is {} bytes (debug info left in?)",
        so.len()
    );
    let (exports, glibc) = dynamic_interface(&so);
    let foreign: Vec<_> = exports
        .iter()
        .filter(|s| !FMI2_CS.contains(&s.as_str()) && !FMI2_ME.contains(&s.as_str()))
        .collect();
    assert!(foreign.is_empty(), "{model_identifier} exports {foreign:?}");
    for f in FMI2_CS {
        assert!(
            exports.iter().any(|e| e == f),
            "{model_identifier} lacks {f}"
        );
    }
    for f in FMI2_ME {
        assert_eq!(
            exports.iter().any(|e| e == f),
            model_exchange,
            "{model_identifier} and {f}"
        );
    }
    let me = if model_exchange { FMI2_ME.len() } else { 0 };
    assert_eq!(exports.len(), FMI2_CS.len() + me);
    assert!(
        !glibc.is_empty(),
        "{model_identifier} names no GLIBC version"
    );
    let newest = glibc.iter().max().unwrap();
    assert!(
        *newest <= (2, 17),
        "{model_identifier} needs GLIBC_{}.{}",
        newest.0,
        newest.1
    );
    eprintln!(
        "{model_identifier}.so: {} bytes, {} exports, newest GLIBC_{}.{}",
        so.len(),
        exports.len(),
        newest.0,
        newest.1
    );
}

#[test]
fn plant_binary_is_portable() {
    check("LuGreMover", true);
}

#[test]
fn controller_binary_is_portable() {
    check("AdaptiveController", false);
}
