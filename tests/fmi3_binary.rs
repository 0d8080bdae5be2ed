//! The packaged FMI 3.0 plant binary (`3.0/LuGreMover.fmu`, `binaries/x86_64-linux/`), loaded
//! with `dlopen` through fmi-sys's fmi3 bindings, as an FMI 3.0 master sees it: against the FMI
//! 2.0 layer driven in-process on the same model it gives the same trace bit for bit, its FMU
//! state serializes into the form the FMI 2.0 layer restores (one snapshot format for both),
//! and a call out of order reaches the master's callback with its cause.

mod common;

use common::raw::Raw;
use fmi2_slave::Model;
use fmi3_slave::sys::{Fmi3Binding, fmi3FMUState, fmi3InstanceEnvironment, fmi3Status, fmi3String};
use fmu_plant::LuGreMover;
use fmu_plant::variables::PlantVar as P;
use std::ffi::{CStr, CString};
use std::io::Read;
use std::ptr::null_mut;
use std::sync::Mutex;

const OK: fmi3Status = fmi3_slave::sys::fmi3Status_fmi3OK;
const ERROR: fmi3Status = fmi3_slave::sys::fmi3Status_fmi3Error;

static SEEN: Mutex<Vec<String>> = Mutex::new(Vec::new());

unsafe extern "C" fn log_message(
    _env: fmi3InstanceEnvironment,
    _status: fmi3Status,
    _category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: the FMU passes a NUL-terminated message valid for the call.
    let text = unsafe { CStr::from_ptr(message) }
        .to_string_lossy()
        .into_owned();
    SEEN.lock().unwrap().push(text);
}

/// The FMI 3.0 plant binary of the packaged archive, written out and loaded.
fn load() -> Fmi3Binding {
    let dir = lugre_servo::package::fmi3_dir(&common::fmu_dir());
    let file = std::fs::File::open(dir.join("LuGreMover.fmu")).expect("FMI 3.0 archive");
    let mut zip = zip::ZipArchive::new(file).expect("zip");
    let mut so = Vec::new();
    zip.by_name("binaries/x86_64-linux/LuGreMover.so")
        .expect("binary")
        .read_to_end(&mut so)
        .unwrap();
    let path = lugre_servo::package::target_dir()
        .expect("the workspace")
        .join("tmp/fmi3_binary_LuGreMover.so");
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, so).unwrap();
    // SAFETY: loading the FMU binary runs no initialisation code beyond the Rust runtime's.
    unsafe { Fmi3Binding::new(&path) }.expect("dlopen")
}

#[test]
fn the_fmi3_binary_steps_as_the_fmi2_layer_and_shares_its_fmu_state_format() {
    let lib = load();
    let name = CString::new("plant3").unwrap();
    let token = LuGreMover::info()
        .description
        .instantiation_token()
        .unwrap();
    let token = CString::new(token).unwrap();
    let c;
    // SAFETY: every call below passes the arguments the FMI 3.0 API defines, on the live
    // instance `c`, with arrays of the counts given.
    unsafe {
        c = lib.fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            c"".as_ptr(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            null_mut(),
            Some(log_message),
            None,
        );
        assert!(!c.is_null());
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        assert_eq!(
            lib.fmi3DoStep(
                c,
                0.0,
                1e-3,
                false,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last
            ),
            ERROR
        );
        let seen = SEEN.lock().unwrap().last().cloned().unwrap_or_default();
        assert_eq!(seen, "fmi3DoStep is not allowed in state Instantiated");
        assert_eq!(
            lib.fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            OK
        );
        assert_eq!(lib.fmi3ExitInitializationMode(c), OK);
    }
    let fmi2 = Raw::<LuGreMover>::started(&common::unique_name("plant2"), &[], &[]);
    let (u, outs) = ([P::U.vr()], [P::X.vr(), P::Vel.vr(), P::F.vr(), P::Z.vr()]);
    let (mut y2, mut y3) = ([0.0; 4], [0.0; 4]);
    let mut state: fmi3FMUState = null_mut();
    let force_at = |t: f64| [1.5 * (3.0 * t).sin()];
    let mut x2 = Vec::new();
    // 12 s under a force that makes the mover stick and slip, across the load step at 10 s.
    for k in 0..12_000 {
        let t = k as f64 * 1e-3;
        let force = force_at(t);
        assert_eq!(fmi2.set(&u, &force), common::raw::OK);
        assert_eq!(fmi2.step(t, 1e-3), common::raw::OK);
        assert_eq!(fmi2.get(&outs, &mut y2), common::raw::OK);
        x2.push(y2[0]);
        // SAFETY: as above.
        unsafe {
            assert_eq!(lib.fmi3SetFloat64(c, u.as_ptr(), 1, force.as_ptr(), 1), OK);
            let (mut event, mut terminate, mut early, mut last) = (true, true, true, 0.0);
            let s = lib.fmi3DoStep(
                c,
                t,
                1e-3,
                false,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            );
            assert_eq!(
                (s, event, terminate, early, last),
                (OK, false, false, false, t + 1e-3)
            );
            assert_eq!(
                lib.fmi3GetFloat64(c, outs.as_ptr(), 4, y3.as_mut_ptr(), 4),
                OK
            );
            if k == 6_000 {
                assert_eq!(lib.fmi3GetFMUState(c, &mut state), OK);
            }
        }
        assert_eq!(y3.map(f64::to_bits), y2.map(f64::to_bits), "t = {t}");
    }
    // The FMI 3.0 binary's state at 6.001 s, serialized, restores in the FMI 2.0 layer.
    let mut size = 0;
    // SAFETY: as above; the buffer has `size` bytes.
    let bytes = unsafe {
        assert_eq!(lib.fmi3SerializedFMUStateSize(c, state, &mut size), OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(
            lib.fmi3SerializeFMUState(c, state, bytes.as_mut_ptr(), size),
            OK
        );
        assert_eq!(lib.fmi3FreeFMUState(c, &mut state), OK);
        lib.fmi3FreeInstance(c);
        bytes
    };
    // Rerun from it in the FMI 2.0 instance: the FMI 2.0 trace from 6.001 s again, bit for bit.
    let mut restored = null_mut();
    assert_eq!(fmi2.deserialize(&bytes, &mut restored), common::raw::OK);
    assert_eq!(fmi2.set_state(restored), common::raw::OK);
    for (k, &x) in x2.iter().enumerate().take(7_000).skip(6_001) {
        let t = k as f64 * 1e-3;
        assert_eq!(fmi2.set(&u, &force_at(t)), common::raw::OK);
        assert_eq!(fmi2.step(t, 1e-3), common::raw::OK);
        assert_eq!(fmi2.get(&outs[..1], &mut y2[..1]), common::raw::OK);
        assert_eq!(y2[0].to_bits(), x.to_bits(), "t = {t}");
    }
}
