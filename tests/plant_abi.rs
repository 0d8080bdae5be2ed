//! The raw C ABI of LuGreMover.so, loaded with fmi-sys's bindings: the cases an importer
//! library never sends (NULL pointers, wrong GUID, an unknown fmuType, NULL arrays).

mod common;

use common::*;
use fmi::fmi2::import::Fmi2Import;
use fmi::traits::FmiImport;
use fmi_sys::fmi2::*;
use std::ffi::CString;
use std::ptr::{null, null_mut};

/// The library, unpacked and loaded once per test process.
fn binding() -> &'static Fmi2Binding {
    static LOADED: std::sync::OnceLock<(Fmi2Import, Fmi2Binding)> = std::sync::OnceLock::new();
    &LOADED.get_or_init(load).1
}

/// The plant's library bound through the `fmi` importer, which unpacked the archive (kept
/// alive with it: the library lives in the importer's folder).
fn load() -> (Fmi2Import, Fmi2Binding) {
    let import = import("LuGreMover");
    init_log_capture();
    let binding = import.binding("LuGreMover").expect("load LuGreMover.so");
    (import, binding)
}

fn callbacks() -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    }
}

fn instantiate(b: &Fmi2Binding, name: &str, ty: fmi2Type, guid: &str) -> fmi2Component {
    let name = CString::new(name).unwrap();
    let guid = CString::new(guid).unwrap();
    let cb = callbacks();
    // SAFETY: valid C strings and callbacks for the duration of the call.
    unsafe { b.fmi2Instantiate(name.as_ptr(), ty, guid.as_ptr(), null(), &cb, 0, 1) }
}

#[test]
fn instantiate_refuses_wrong_guid_unknown_type_and_null_name() {
    let b = binding();
    let guid = &fmu_plant::fmu_info().guid;
    let name = unique_name("guid");
    assert!(
        instantiate(
            b,
            &name,
            fmi2Type_fmi2CoSimulation,
            "{00000000-0000-0000-0000-000000000000}"
        )
        .is_null()
    );
    assert_logged(&name, "GUID mismatch");
    // The plant has both interfaces: a model-exchange instance is made (tests/plant_me.rs); an
    // fmuType that is neither is refused.
    let name = unique_name("me");
    let me = instantiate(b, &name, fmi2Type_fmi2ModelExchange, guid);
    assert!(!me.is_null());
    // SAFETY: a live instance, freed once.
    unsafe { b.fmi2FreeInstance(me) };
    let name = unique_name("type");
    assert!(instantiate(b, &name, 7, guid).is_null());
    assert_logged(
        &name,
        "fmuType = 7 is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)",
    );
    let cb = callbacks();
    let g = CString::new(guid.as_str()).unwrap();
    // SAFETY: a NULL instance name is what is being tested; everything else is valid.
    let c = unsafe {
        b.fmi2Instantiate(
            null(),
            fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            null(),
            &cb,
            0,
            1,
        )
    };
    assert!(c.is_null());
    assert_logged("", "instanceName is NULL");
    // SAFETY: NULL callbacks must give NULL, not a crash.
    let c = unsafe {
        b.fmi2Instantiate(
            g.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            null(),
            null(),
            0,
            1,
        )
    };
    assert!(c.is_null());
}

#[test]
fn null_pointers_and_arrays_get_errors_not_crashes() {
    let b = binding();
    let guid = &fmu_plant::fmu_info().guid;
    let name = unique_name("null");
    // SAFETY (whole test): every pointer passed is valid or deliberately NULL, which the FMU
    // must refuse.
    unsafe {
        assert_eq!(b.fmi2DoStep(null_mut(), 0.0, 1e-3, 1), fmi2Status_fmi2Error);
        assert_eq!(
            b.fmi2EnterInitializationMode(null_mut()),
            fmi2Status_fmi2Error
        );
        b.fmi2FreeInstance(null_mut());
        let c = instantiate(b, &name, fmi2Type_fmi2CoSimulation, guid);
        assert!(!c.is_null());
        assert_eq!(
            b.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            fmi2Status_fmi2OK
        );
        assert_eq!(b.fmi2EnterInitializationMode(c), fmi2Status_fmi2OK);
        assert_eq!(b.fmi2ExitInitializationMode(c), fmi2Status_fmi2OK);
        // nvr = 0 with NULL arrays is legal.
        assert_eq!(b.fmi2GetReal(c, null(), 0, null_mut()), fmi2Status_fmi2OK);
        assert_eq!(b.fmi2SetReal(c, null(), 0, null()), fmi2Status_fmi2OK);
        assert_eq!(b.fmi2SetDebugLogging(c, 1, 0, null()), fmi2Status_fmi2OK);
        // nvr > 0 with NULL arrays is not.
        let vr = [0u32];
        assert_eq!(
            b.fmi2GetReal(c, vr.as_ptr(), 1, null_mut()),
            fmi2Status_fmi2Error
        );
        assert_logged(&name, "fmi2GetReal: NULL array with nvr > 0");
        assert_eq!(
            b.fmi2SetReal(c, null(), 1, [1.0].as_ptr()),
            fmi2Status_fmi2Error
        );
        status_queries_and_unsupported_calls(b, c, &name);
        let status = b.fmi2DoStep(c, 0.0, 1e-3, 1);
        assert_eq!(status, fmi2Status_fmi2OK, "{:?}", log_lines(&name));
        b.fmi2FreeInstance(c);
    }
}

/// The status queries with NULL outputs, a NULL category, a wrong base type and the unsupported
/// calls of a started instance `c`: each refused with its reason logged.
///
/// # Safety
/// `c` is a live instance of `b`'s FMU.
unsafe fn status_queries_and_unsupported_calls(b: &Fmi2Binding, c: fmi2Component, name: &str) {
    let vr = [0u32];
    // SAFETY: `c` is live (the caller's contract); every other pointer is valid or deliberately
    // NULL, which the FMU must refuse.
    unsafe {
        assert_eq!(
            b.fmi2GetRealStatus(c, fmi2StatusKind_fmi2LastSuccessfulTime, null_mut()),
            fmi2Status_fmi2Error
        );
        let mut t = -1.0;
        assert_eq!(
            b.fmi2GetRealStatus(c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t),
            fmi2Status_fmi2OK
        );
        assert_eq!(t, 0.0);
        let mut s = 0;
        assert_eq!(
            b.fmi2GetStatus(c, fmi2StatusKind_fmi2DoStepStatus, &mut s),
            fmi2Status_fmi2Discard
        );
        assert_logged(name, "never returns fmi2Pending");
        let cats = [null()];
        assert_eq!(
            b.fmi2SetDebugLogging(c, 1, 1, cats.as_ptr()),
            fmi2Status_fmi2Error
        );
        assert_logged(name, "a category name is NULL");
        assert_eq!(
            b.fmi2GetString(c, vr.as_ptr(), 1, [null()].as_mut_ptr()),
            fmi2Status_fmi2Error
        );
        assert_logged(name, "is of type Real, not String");
        assert_eq!(
            b.fmi2GetDirectionalDerivative(
                c,
                vr.as_ptr(),
                1,
                vr.as_ptr(),
                1,
                [1.0].as_ptr(),
                [0.0].as_mut_ptr()
            ),
            fmi2Status_fmi2Error
        );
        assert_logged(
            name,
            "fmi2GetDirectionalDerivative: not supported (providesDirectionalDerivative of <CoSimulation> is false",
        );
        assert_eq!(b.fmi2CancelStep(c), fmi2Status_fmi2Error);
        assert_logged(name, "canRunAsynchronuously");
    }
}

#[test]
fn version_and_platform() {
    let b = binding();
    // SAFETY: both return static C strings.
    unsafe {
        assert_eq!(
            std::ffi::CStr::from_ptr(b.fmi2GetVersion())
                .to_str()
                .unwrap(),
            "2.0"
        );
        assert_eq!(
            std::ffi::CStr::from_ptr(b.fmi2GetTypesPlatform())
                .to_str()
                .unwrap(),
            "default"
        );
    }
}
