//! The binaries inside the packaged archives load on glibc 2.17 and later, export the functions
//! of their FMI version and nothing else (FMI 2.0: `binaries/linux64/`, FMI 3.0 in `3.0/`:
//! `binaries/x86_64-linux/`), and are small (no debug info): read from the .fmu files as a user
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

/// Every function of the FMI 3.0 API (common, model exchange, co-simulation, scheduled
/// execution): an FMI 3.0 binary exports them all, those it does not offer answering fmi3Error.
const FMI3: [&str; 75] = [
    // Common: inquire version, instantiate and free, modes, debug logging.
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    // Getting and setting variable values.
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    // Dependencies, FMU state, derivatives, configuration mode.
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    // Clocks and discrete states.
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    // Model exchange.
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    // Co-simulation and scheduled execution.
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

const MAX_BYTES: usize = 2 << 20;

/// (archive, binary entry) of an FMU's FMI 2.0 or FMI 3.0 archive.
fn location(model_identifier: &str, fmi3: bool) -> (std::path::PathBuf, String) {
    if fmi3 {
        let dir = lugre_servo::package::fmi3_dir(&common::fmu_dir());
        let entry = format!("binaries/x86_64-linux/{model_identifier}.so");
        (dir.join(format!("{model_identifier}.fmu")), entry)
    } else {
        let entry = format!("binaries/linux64/{model_identifier}.so");
        (common::fmu_path(model_identifier), entry)
    }
}

fn binary(model_identifier: &str, fmi3: bool) -> Vec<u8> {
    let (archive, name) = location(model_identifier, fmi3);
    let file = std::fs::File::open(archive).expect("archive");
    let mut zip = zip::ZipArchive::new(file).expect("zip");
    let mut entry = zip.by_name(&name).expect("binary in the archive");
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

/// Which binary of an FMU: FMI 2.0 (exporting the model-exchange functions exactly when its
/// description declares `<ModelExchange>`) or FMI 3.0.
#[derive(Clone, Copy)]
enum Api {
    Fmi2 { model_exchange: bool },
    Fmi3,
}

fn check(model_identifier: &str, api: Api) {
    let so = binary(model_identifier, matches!(api, Api::Fmi3));
    let expected: Vec<&str> = match api {
        Api::Fmi3 => FMI3.to_vec(),
        Api::Fmi2 { model_exchange } => {
            let me: &[&str] = if model_exchange { &FMI2_ME } else { &[] };
            FMI2_CS.iter().chain(me).copied().collect()
        }
    };
    assert!(
        so.len() <= MAX_BYTES,
        "{model_identifier}.so is {} bytes (debug info left in?)",
        so.len()
    );
    let (exports, glibc) = dynamic_interface(&so);
    let foreign: Vec<_> = exports
        .iter()
        .filter(|s| !expected.contains(&s.as_str()))
        .collect();
    assert!(foreign.is_empty(), "{model_identifier} exports {foreign:?}");
    for f in &expected {
        assert!(
            exports.iter().any(|e| e == f),
            "{model_identifier} lacks {f}"
        );
    }
    assert_eq!(exports.len(), expected.len());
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
    check(
        "LuGreMover",
        Api::Fmi2 {
            model_exchange: true,
        },
    );
}

#[test]
fn controller_binary_is_portable() {
    check(
        "AdaptiveController",
        Api::Fmi2 {
            model_exchange: true,
        },
    );
}

#[test]
fn fmi3_plant_binary_is_portable_and_exports_the_fmi3_api() {
    check("LuGreMover", Api::Fmi3);
}

#[test]
fn fmi3_controller_binary_is_portable_and_exports_the_fmi3_api() {
    check("AdaptiveController", Api::Fmi3);
}
