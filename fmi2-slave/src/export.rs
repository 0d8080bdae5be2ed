//! `export_fmi2!`: the C symbols of an FMI 2.0 FMU (co-simulation, and model exchange if the
//! model has it), each one line into `abi`, each checked at compile time against fmi-sys's
//! `fmi2XxxTYPE` signature, each inside a panic boundary that the macro writes, so that no
//! exported function can go without one.

/// Exports every FMI 2.0 common and co-simulation function for the model type `$model`;
/// `export_fmi2!(T, model_exchange)` also every model-exchange function, for a model that
/// implements [`crate::ModelExchange`] and declares `<ModelExchange>`. Expand it once, at the
/// root of the FMU's cdylib crate.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        $crate::__fmi2_common_exports!($model);
        const _: () = {
            use $crate::__abi as abi;
            use $crate::sys::*;
            // SAFETY (the body): as in `__fmi2_common_exports!`.
            $crate::__fmi2_exports! {
                unsafe fn fmi2GetDirectionalDerivative(c: fmi2Component, _u: *const fmi2ValueReference, _nu: usize,
                    _z: *const fmi2ValueReference, _nz: usize, _dv: *const fmi2Real, _dz: *mut fmi2Real) -> fmi2Status {
                    abi::unsupported::<$model>(c, $crate::Call::GetDirectionalDerivative, "providesDirectionalDerivative")
                } as fmi2GetDirectionalDerivativeTYPE;
                unsafe fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                    abi::exit_initialization_mode::<$model>(c)
                } as fmi2ExitInitializationModeTYPE;
            }
        };
    };
    ($model:ty, model_exchange) => {
        $crate::__fmi2_common_exports!($model);
        const _: () = {
            use $crate::__abi as abi;
            use $crate::sys::*;
            // SAFETY (every body below): as in `__fmi2_common_exports!`.
            $crate::__fmi2_exports! {
                unsafe fn fmi2GetDirectionalDerivative(c: fmi2Component, unknowns: *const fmi2ValueReference, nz: usize,
                    knowns: *const fmi2ValueReference, nv: usize, dv: *const fmi2Real, dz: *mut fmi2Real) -> fmi2Status {
                    abi::get_directional_derivative::<$model>(c, (unknowns, nz), (knowns, nv), dv, dz)
                } as fmi2GetDirectionalDerivativeTYPE;
                unsafe fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                    abi::exit_initialization_mode_me::<$model>(c)
                } as fmi2ExitInitializationModeTYPE;
                unsafe fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                    abi::enter_event_mode::<$model>(c)
                } as fmi2EnterEventModeTYPE;
                unsafe fn fmi2NewDiscreteStates(c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status {
                    abi::new_discrete_states::<$model>(c, info)
                } as fmi2NewDiscreteStatesTYPE;
                unsafe fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                    abi::enter_continuous_time_mode::<$model>(c)
                } as fmi2EnterContinuousTimeModeTYPE;
                unsafe fn fmi2CompletedIntegratorStep(c: fmi2Component, no_prior: fmi2Boolean, enter: *mut fmi2Boolean,
                    terminate: *mut fmi2Boolean) -> fmi2Status {
                    abi::completed_integrator_step::<$model>(c, no_prior, enter, terminate)
                } as fmi2CompletedIntegratorStepTYPE;
                unsafe fn fmi2SetTime(c: fmi2Component, t: fmi2Real) -> fmi2Status {
                    abi::set_time::<$model>(c, t)
                } as fmi2SetTimeTYPE;
                unsafe fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status {
                    abi::set_continuous_states::<$model>(c, x, nx)
                } as fmi2SetContinuousStatesTYPE;
                unsafe fn fmi2GetDerivatives(c: fmi2Component, dx: *mut fmi2Real, nx: usize) -> fmi2Status {
                    abi::get_derivatives::<$model>(c, dx, nx)
                } as fmi2GetDerivativesTYPE;
                unsafe fn fmi2GetEventIndicators(c: fmi2Component, z: *mut fmi2Real, ni: usize) -> fmi2Status {
                    abi::get_event_indicators::<$model>(c, z, ni)
                } as fmi2GetEventIndicatorsTYPE;
                unsafe fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status {
                    abi::get_continuous_states::<$model>(c, x, nx)
                } as fmi2GetContinuousStatesTYPE;
                unsafe fn fmi2GetNominalsOfContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status {
                    abi::get_nominals_of_continuous_states::<$model>(c, x, nx)
                } as fmi2GetNominalsOfContinuousStatesTYPE;
            }
        };
    };
}

/// The functions of [`export_fmi2!`] that every FMU of the layer exports: the common and
/// co-simulation ones but fmi2GetDirectionalDerivative and fmi2ExitInitializationMode, whose
/// bodies depend on the interfaces.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_common_exports {
    ($model:ty) => {
        const _: () = {
            use $crate::__abi as abi;
            use $crate::sys::*;

            $crate::__fmi2_exports! {
                fn fmi2GetTypesPlatform() -> fmi2String { abi::get_types_platform() } as fmi2GetTypesPlatformTYPE;
                fn fmi2GetVersion() -> fmi2String { abi::get_version() } as fmi2GetVersionTYPE;
            }

            // SAFETY (every body below): the master calls with the arguments the FMI 2.0 API
            // defines for the function, which is the contract of each `abi` function
            // (module `abi`, "Safety").
            $crate::__fmi2_exports! {
                unsafe fn fmi2FreeInstance(c: fmi2Component) -> () {
                    abi::free_instance::<$model>(c)
                } as fmi2FreeInstanceTYPE;
                unsafe fn fmi2SetDebugLogging(c: fmi2Component, on: fmi2Boolean, n: usize, cats: *const fmi2String) -> fmi2Status {
                    abi::set_debug_logging::<$model>(c, on, n, cats)
                } as fmi2SetDebugLoggingTYPE;
                unsafe fn fmi2Instantiate(name: fmi2String, ty: fmi2Type, guid: fmi2String, _resources: fmi2String,
                    functions: *const fmi2CallbackFunctions, _visible: fmi2Boolean, logging_on: fmi2Boolean) -> fmi2Component {
                    abi::instantiate::<$model>(name, ty, guid, functions, logging_on)
                } as fmi2InstantiateTYPE;
                unsafe fn fmi2SetupExperiment(c: fmi2Component, tol_defined: fmi2Boolean, tol: fmi2Real, start: fmi2Real,
                    stop_defined: fmi2Boolean, stop: fmi2Real) -> fmi2Status {
                    abi::setup_experiment::<$model>(c, tol_defined, tol, start, stop_defined, stop)
                } as fmi2SetupExperimentTYPE;
                unsafe fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                    abi::enter_initialization_mode::<$model>(c)
                } as fmi2EnterInitializationModeTYPE;
                unsafe fn fmi2Terminate(c: fmi2Component) -> fmi2Status { abi::terminate::<$model>(c) } as fmi2TerminateTYPE;
                unsafe fn fmi2Reset(c: fmi2Component) -> fmi2Status { abi::reset::<$model>(c) } as fmi2ResetTYPE;
                unsafe fn fmi2SetRealInputDerivatives(c: fmi2Component, _vr: *const fmi2ValueReference, _n: usize,
                    _order: *const fmi2Integer, _v: *const fmi2Real) -> fmi2Status {
                    abi::unsupported::<$model>(c, $crate::Call::SetRealInputDerivatives, "canInterpolateInputs")
                } as fmi2SetRealInputDerivativesTYPE;
                unsafe fn fmi2GetRealOutputDerivatives(c: fmi2Component, _vr: *const fmi2ValueReference, _n: usize,
                    _order: *const fmi2Integer, _v: *mut fmi2Real) -> fmi2Status {
                    abi::unsupported::<$model>(c, $crate::Call::GetRealOutputDerivatives, "maxOutputDerivativeOrder > 0")
                } as fmi2GetRealOutputDerivativesTYPE;
                unsafe fn fmi2DoStep(c: fmi2Component, t: fmi2Real, h: fmi2Real, no_prior: fmi2Boolean) -> fmi2Status {
                    abi::do_step::<$model>(c, t, h, no_prior)
                } as fmi2DoStepTYPE;
                unsafe fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                    abi::unsupported::<$model>(c, $crate::Call::CancelStep, "canRunAsynchronuously")
                } as fmi2CancelStepTYPE;
            }
            $crate::__fmu_state_exports! { $model; fmi2Component, fmi2FMUstate, fmi2Byte;
                fmi2GetFMUstate as fmi2GetFMUstateTYPE, fmi2SetFMUstate as fmi2SetFMUstateTYPE,
                fmi2FreeFMUstate as fmi2FreeFMUstateTYPE,
                fmi2SerializedFMUstateSize as fmi2SerializedFMUstateSizeTYPE,
                fmi2SerializeFMUstate as fmi2SerializeFMUstateTYPE,
                fmi2DeSerializeFMUstate as fmi2DeSerializeFMUstateTYPE
            }
            $crate::__fmi2_array_exports! { $model;
                fmi2GetReal => get_real(*mut fmi2Real) as fmi2GetRealTYPE;
                fmi2GetInteger => get_integer(*mut fmi2Integer) as fmi2GetIntegerTYPE;
                fmi2GetBoolean => get_boolean(*mut fmi2Boolean) as fmi2GetBooleanTYPE;
                fmi2GetString => get_string(*mut fmi2String) as fmi2GetStringTYPE;
                fmi2SetReal => set_real(*const fmi2Real) as fmi2SetRealTYPE;
                fmi2SetInteger => set_integer(*const fmi2Integer) as fmi2SetIntegerTYPE;
                fmi2SetBoolean => set_boolean(*const fmi2Boolean) as fmi2SetBooleanTYPE;
                fmi2SetString => set_string(*const fmi2String) as fmi2SetStringTYPE;
            }
            $crate::__fmi2_status_exports! { $model;
                fmi2GetStatus => get_status(fmi2Status) as fmi2GetStatusTYPE;
                fmi2GetRealStatus => get_real_status(fmi2Real) as fmi2GetRealStatusTYPE;
                fmi2GetIntegerStatus => get_integer_status(fmi2Integer) as fmi2GetIntegerStatusTYPE;
                fmi2GetBooleanStatus => get_boolean_status(fmi2Boolean) as fmi2GetBooleanStatusTYPE;
                fmi2GetStringStatus => get_string_status(fmi2String) as fmi2GetStringStatusTYPE;
            }

            // When the binary is unloaded (dlclose, or the process exits), free the model
            // description built in it: a master that loads and unloads the FMU around every
            // instance would otherwise leak one each time.
            #[cfg(target_os = "linux")]
            #[used]
            #[unsafe(link_section = ".fini_array")]
            static RELEASE_INFO: extern "C" fn() = {
                extern "C" fn release_info() {
                    if let Some(cell) = <$model as $crate::Model>::info_cell() {
                        // SAFETY: the binary is being unloaded: no FMI call is running or will run
                        // on the code and data of this load (FMI 2.0: the master frees its
                        // instances before unloading), and no instance keeps a reference to the
                        // description across calls.
                        unsafe { cell.release() }
                    }
                }
                release_info
            };
        };
    };
}

/// The six FMU-state functions, the same in FMI 2.0 and FMI 3.0 but for their names and the
/// names of their C types (the instance, the state pointer, a byte), which the caller gives.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmu_state_exports {
    ($model:ty; $instance:ident, $state:ident, $byte:ident;
        $get:ident as $get_t:ident, $set:ident as $set_t:ident, $free:ident as $free_t:ident,
        $size:ident as $size_t:ident, $ser:ident as $ser_t:ident, $de:ident as $de_t:ident) => {
        // SAFETY (every body): as in the export macro that expands this one: the master calls
        // with the arguments its standard defines for the function, the `abi` function's
        // contract. (fmi2Status and fmi3Status are both the C unsigned int.)
        $crate::__fmi2_exports! {
            unsafe fn $get(c: $instance, s: *mut $state) -> ::std::ffi::c_uint {
                abi::get_fmu_state::<$model>(c, s)
            } as $get_t;
            unsafe fn $set(c: $instance, s: $state) -> ::std::ffi::c_uint { abi::set_fmu_state::<$model>(c, s) } as $set_t;
            unsafe fn $free(c: $instance, s: *mut $state) -> ::std::ffi::c_uint {
                abi::free_fmu_state::<$model>(c, s)
            } as $free_t;
            unsafe fn $size(c: $instance, s: $state, size: *mut usize) -> ::std::ffi::c_uint {
                abi::serialized_fmu_state_size::<$model>(c, s, size)
            } as $size_t;
            unsafe fn $ser(c: $instance, s: $state, bytes: *mut $byte, size: usize) -> ::std::ffi::c_uint {
                abi::serialize_fmu_state::<$model>(c, s, bytes, size)
            } as $ser_t;
            unsafe fn $de(c: $instance, bytes: *const $byte, size: usize, s: *mut $state) -> ::std::ffi::c_uint {
                abi::deserialize_fmu_state::<$model>(c, bytes, size, s)
            } as $de_t;
        }
    };
}

/// The eight fmi2Get/SetXxx functions, which differ only in their value array's type.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_array_exports {
    ($model:ty; $($name:ident => $abi:ident($values:ty) as $check:ident;)*) => {
        // SAFETY (every body): as in `export_fmi2!`.
        $crate::__fmi2_exports! {
            $(
                unsafe fn $name(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: $values) -> fmi2Status {
                    $crate::__abi::$abi::<$model>(c, vr, n, v)
                } as $check;
            )*
        }
    };
}

/// The five fmi2GetXxxStatus functions, which differ only in their output's type.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_status_exports {
    ($model:ty; $($name:ident => $abi:ident($value:ty) as $check:ident;)*) => {
        // SAFETY (every body): as in `export_fmi2!`.
        $crate::__fmi2_exports! {
            $(
                unsafe fn $name(c: fmi2Component, k: fmi2StatusKind, v: *mut $value) -> fmi2Status {
                    $crate::__abi::$abi::<$model>(c, k, v)
                } as $check;
            )*
        }
    };
}

/// Writes each exported function of [`export_fmi2!`] with its compile-time signature check and
/// its panic boundary. A function declared `unsafe fn` has a raw-pointer contract: its body runs
/// as one `unsafe` block, justified once where the macro is invoked.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_exports {
    ($(fn $name:ident($($arg:ident: $t:ty),*) -> $ret:ty { $($body:tt)* } as $check:ident;)*) => {
        $(
            #[unsafe(no_mangle)]
            #[allow(non_snake_case)]
            pub extern "C" fn $name($($arg: $t),*) -> $ret {
                $crate::__abi::panic_boundary(|| { $($body)* })
            }
            // The signature must be the standard's, or this does not compile.
            const _: $check = Some($name);
        )*
    };
    ($(unsafe fn $name:ident($($arg:ident: $t:ty),*) -> $ret:ty { $($body:tt)* } as $check:ident;)*) => {
        $(
            #[unsafe(no_mangle)]
            #[allow(non_snake_case)]
            pub unsafe extern "C" fn $name($($arg: $t),*) -> $ret {
                $crate::__abi::panic_boundary(|| unsafe { $($body)* })
            }
            // The signature must be the standard's, or this does not compile.
            const _: $check = Some($name);
        )*
    };
}
