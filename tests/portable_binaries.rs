//! The binaries inside the packaged archives, read from the .fmu files as a user gets them: each
//! archive carries the binary of every platform built (x86-64 Linux always; x86-64 Windows and,
//! in FMI 3.0, aarch64 Linux wherever the cross toolchains are, which CI requires), each
//! exports the functions of its FMI version and nothing else, is small (stripped), names no
//! path of the machine that built it, and the Linux ones load on glibc 2.17 and later. ELF files
//! are read with the `object` crate, the Windows DLLs' export and import tables with mingw's
//! objdump.

mod common;

use lugre_servo::package::{Platform, Standard, cross_platforms, fmi3_dir};
use object::Endianness;
use object::elf::{
    EM_AARCH64, EM_X86_64, FileHeader64, SHN_UNDEF, SHT_DYNSYM, STB_GLOBAL, STB_WEAK,
};
use object::read::elf::{FileHeader, Sym};
use std::io::Read;
use std::process::Command;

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

/// The platforms the archives must carry: x86-64 Linux and every platform whose cross
/// toolchain is here (under CI=true all of them, or packaging fails).
fn platforms() -> Vec<Platform> {
    let (cross, _) = cross_platforms().expect("CI has every cross toolchain");
    std::iter::once(Platform::Linux64).chain(cross).collect()
}

fn archive(model_identifier: &str, standard: Standard) -> zip::ZipArchive<std::fs::File> {
    let dir = match standard {
        Standard::Fmi2 => common::fmu_dir(),
        Standard::Fmi3 => fmi3_dir(&common::fmu_dir()),
    };
    let file = std::fs::File::open(dir.join(format!("{model_identifier}.fmu"))).expect("archive");
    zip::ZipArchive::new(file).expect("zip")
}

fn binary(model_identifier: &str, standard: Standard, platform: Platform) -> Vec<u8> {
    let name = platform
        .binary_entry(standard, model_identifier)
        .expect("a folder of the standard");
    let mut zip = archive(model_identifier, standard);
    let mut entry = zip.by_name(&name).expect("binary in the archive");
    let mut bytes = Vec::new();
    entry.read_to_end(&mut bytes).expect("read");
    bytes
}

/// (exported symbols, imported DLLs) of a PE file, from `objdump -p`.
fn pe_interface(dll: &[u8], name: &str) -> (Vec<String>, Vec<String>) {
    let path = lugre_servo::package::target_dir()
        .expect("the workspace")
        .join(format!("tmp/portable_{name}.dll"));
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, dll).unwrap();
    let out = Command::new("x86_64-w64-mingw32-objdump")
        .arg("-p")
        .arg(&path)
        .output()
        .expect("mingw's objdump (binutils-mingw-w64-x86-64)");
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("file format pei-x86-64"),
        "{name}: not a PE32+ x86-64 file"
    );
    let exports = text
        .split("[Ordinal/Name Pointer] Table")
        .nth(1)
        .expect("an export table")
        .lines()
        .skip(1)
        .take_while(|l| l.trim_start().starts_with('['))
        .map(|l| l.split(']').nth(1).unwrap().trim().to_owned())
        .collect();
    let imports = text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("DLL Name: "))
        .map(|d| d.to_ascii_lowercase())
        .collect();
    (exports, imports)
}

/// The DLLs every Windows 10 has: a DLL of mingw's runtime (libgcc_s, libwinpthread) would
/// not load on a user's machine.
const SYSTEM_DLLS: [&str; 7] = [
    "kernel32.dll",
    "ntdll.dll",
    "msvcrt.dll",
    "userenv.dll",
    "ws2_32.dll",
    "bcryptprimitives.dll",
    "api-ms-win-core-synch-l1-2-0.dll",
];

/// (machine, exported symbols, GLIBC versions needed as (major, minor)).
fn dynamic_interface(data: &[u8]) -> (object::elf::Machine, Vec<String>, Vec<(u32, u32)>) {
    let elf = FileHeader64::<Endianness>::parse(data).expect("ELF64");
    let endian = elf.endian().expect("endian");
    let machine = elf.e_machine(endian);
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
    (machine, exports, glibc)
}

/// Which binary of an FMU: FMI 2.0 (exporting the model-exchange functions exactly when its
/// description declares `<ModelExchange>`) or FMI 3.0.
#[derive(Clone, Copy)]
enum Api {
    Fmi2 { model_exchange: bool },
    Fmi3,
}

/// Paths of the build machine a binary must not name (panic locations are remapped).
fn build_paths() -> Vec<String> {
    let mut paths = vec![
        lugre_servo::package::workspace_root()
            .expect("the workspace")
            .display()
            .to_string(),
        "/usr/lib/rustlib/src".to_owned(),
    ];
    if let Some(home) = std::env::var_os("HOME") {
        paths.push(format!("{}/.cargo/registry", home.to_string_lossy()));
    }
    paths
}

fn check(model_identifier: &str, api: Api) {
    let standard = match api {
        Api::Fmi3 => Standard::Fmi3,
        Api::Fmi2 { .. } => Standard::Fmi2,
    };
    let expected_platforms: Vec<Platform> = platforms()
        .into_iter()
        .filter(|p| p.standards().contains(&standard))
        .collect();
    let zip = archive(model_identifier, standard);
    let mut carried: Vec<String> = zip
        .file_names()
        .map(|n| n.expect("an entry name").into_owned())
        .filter(|n| n.starts_with("binaries/"))
        .collect();
    carried.sort();
    let mut wanted: Vec<String> = expected_platforms
        .iter()
        .map(|p| p.binary_entry(standard, model_identifier).unwrap())
        .collect();
    wanted.sort();
    assert_eq!(
        carried, wanted,
        "{model_identifier}: the binaries of the archive"
    );
    for platform in expected_platforms {
        check_binary(model_identifier, api, standard, platform);
    }
}

fn check_binary(model_identifier: &str, api: Api, standard: Standard, platform: Platform) {
    let so = binary(model_identifier, standard, platform);
    let what = format!("{model_identifier} {standard:?} {}", platform.name());
    let expected: Vec<&str> = match api {
        Api::Fmi3 => FMI3.to_vec(),
        Api::Fmi2 { model_exchange } => {
            let me: &[&str] = if model_exchange { &FMI2_ME } else { &[] };
            FMI2_CS.iter().chain(me).copied().collect()
        }
    };
    assert!(
        so.len() <= MAX_BYTES,
        "{what}: {} bytes (debug info left in?)",
        so.len()
    );
    for path in build_paths() {
        assert!(
            !so.windows(path.len()).any(|w| w == path.as_bytes()),
            "{what} names the build machine's {path}"
        );
    }
    let (exports, floor) = match platform {
        Platform::Win64 => {
            let (exports, imports) = pe_interface(&so, &what.replace(' ', "_"));
            let foreign: Vec<_> = imports
                .iter()
                .filter(|d| !SYSTEM_DLLS.contains(&d.as_str()))
                .collect();
            assert!(foreign.is_empty(), "{what} imports {foreign:?}");
            (exports, format!("imports {}", imports.join(" ")))
        }
        Platform::Linux64 | Platform::Aarch64Linux => {
            let (machine, exports, glibc) = dynamic_interface(&so);
            let want = if platform == Platform::Linux64 {
                EM_X86_64
            } else {
                EM_AARCH64
            };
            assert_eq!(machine, want, "{what}: ELF machine");
            assert!(!glibc.is_empty(), "{what} names no GLIBC version");
            let newest = *glibc.iter().max().unwrap();
            assert!(
                newest <= (2, 17),
                "{what} needs GLIBC_{}.{}",
                newest.0,
                newest.1
            );
            (exports, format!("newest GLIBC_{}.{}", newest.0, newest.1))
        }
    };
    let foreign: Vec<_> = exports
        .iter()
        .filter(|s| !expected.contains(&s.as_str()))
        .collect();
    assert!(foreign.is_empty(), "{what} exports {foreign:?}");
    for f in &expected {
        assert!(exports.iter().any(|e| e == f), "{what} lacks {f}");
    }
    assert_eq!(exports.len(), expected.len());
    eprintln!(
        "{what}: {} bytes, {} exports, {floor}",
        so.len(),
        exports.len()
    );
}

#[test]
fn under_ci_every_archive_carries_every_platform() {
    let (_, left_out) = cross_platforms().expect("CI has every cross toolchain");
    if std::env::var("CI").as_deref() == Ok("true") {
        assert_eq!(platforms(), Platform::ALL.to_vec());
    }
    for (p, why) in left_out {
        assert!(why.starts_with("missing "), "{}: {why}", p.name());
    }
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
