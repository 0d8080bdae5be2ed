//! `export_fmi3!`: every C symbol of the FMI 3.0 API, each one call into `abi`, each checked at
//! compile time against fmi-sys's `fmi3XxxTYPE` and inside the panic boundary, both written by
//! fmi2-slave's export-writing macro (`__fmi2_exports!`, which knows nothing of the version).

/// Exports every FMI 3.0 function for the model type `$model`: the co-simulation ones working,
/// the others (model exchange, scheduled execution, event mode, clocks, derivatives,
/// configuration mode) answering fmi3Error, or NULL, with the reason in the log;
/// `export_fmi3!(T, model_exchange)` also the model-exchange ones working and
/// fmi3GetDirectionalDerivative in model exchange, for a model that implements
/// [`fmi2_slave::ModelExchange`] and declares `<ModelExchange>` (the same switch as
/// `export_fmi2!`'s). Expand it once, at the root of the FMU's FMI 3.0 cdylib crate.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        $crate::__fmi3_common_exports!($model);
        const _: () = {
            use $crate::__abi as abi;
            use $crate::sys::*;
            use $crate::Call;
            // SAFETY (every body below): as in `__fmi3_common_exports!`.
            $crate::__fmi2_slave::__fmi2_exports! {
                unsafe fn fmi3InstantiateModelExchange(name: fmi3String, _token: fmi3String, _resources: fmi3String,
                    _visible: fmi3Boolean, _logging_on: fmi3Boolean, env: fmi3InstanceEnvironment,
                    log: fmi3LogMessageCallback) -> fmi3Instance {
                    abi::instantiate_other::<$model>("fmi3InstantiateModelExchange", name, env, log)
                } as fmi3InstantiateModelExchangeTYPE;
                unsafe fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
                    abi::exit_initialization_mode::<$model>(c)
                } as fmi3ExitInitializationModeTYPE;
                unsafe fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::EnterEventMode)
                } as fmi3EnterEventModeTYPE;
                unsafe fn fmi3UpdateDiscreteStates(c: fmi3Instance, _a: *mut fmi3Boolean, _b: *mut fmi3Boolean,
                    _d: *mut fmi3Boolean, _e: *mut fmi3Boolean, _f: *mut fmi3Boolean, _t: *mut fmi3Float64) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::UpdateDiscreteStates)
                } as fmi3UpdateDiscreteStatesTYPE;
                unsafe fn fmi3GetDirectionalDerivative(c: fmi3Instance, _u: *const fmi3ValueReference, _nu: usize,
                    _k: *const fmi3ValueReference, _nk: usize, _seed: *const fmi3Float64, _ns: usize,
                    _sens: *mut fmi3Float64, _nsens: usize) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::GetDirectionalDerivative)
                } as fmi3GetDirectionalDerivativeTYPE;
                unsafe fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::EnterContinuousTimeMode)
                } as fmi3EnterContinuousTimeModeTYPE;
                unsafe fn fmi3CompletedIntegratorStep(c: fmi3Instance, _no_prior: fmi3Boolean, _event: *mut fmi3Boolean,
                    _term: *mut fmi3Boolean) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::CompletedIntegratorStep)
                } as fmi3CompletedIntegratorStepTYPE;
                unsafe fn fmi3SetTime(c: fmi3Instance, _t: fmi3Float64) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::SetTime)
                } as fmi3SetTimeTYPE;
                unsafe fn fmi3SetContinuousStates(c: fmi3Instance, _x: *const fmi3Float64, _n: usize) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::SetContinuousStates)
                } as fmi3SetContinuousStatesTYPE;
                unsafe fn fmi3GetContinuousStateDerivatives(c: fmi3Instance, _dx: *mut fmi3Float64, _n: usize) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::GetContinuousStateDerivatives)
                } as fmi3GetContinuousStateDerivativesTYPE;
                unsafe fn fmi3GetEventIndicators(c: fmi3Instance, _z: *mut fmi3Float64, _n: usize) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::GetEventIndicators)
                } as fmi3GetEventIndicatorsTYPE;
                unsafe fn fmi3GetContinuousStates(c: fmi3Instance, _x: *mut fmi3Float64, _n: usize) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::GetContinuousStates)
                } as fmi3GetContinuousStatesTYPE;
                unsafe fn fmi3GetNominalsOfContinuousStates(c: fmi3Instance, _x: *mut fmi3Float64, _n: usize) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::GetNominalsOfContinuousStates)
                } as fmi3GetNominalsOfContinuousStatesTYPE;
                unsafe fn fmi3GetNumberOfEventIndicators(c: fmi3Instance, _n: *mut usize) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::GetNumberOfEventIndicators)
                } as fmi3GetNumberOfEventIndicatorsTYPE;
                unsafe fn fmi3GetNumberOfContinuousStates(c: fmi3Instance, _n: *mut usize) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::GetNumberOfContinuousStates)
                } as fmi3GetNumberOfContinuousStatesTYPE;
            }
        };
    };
    ($model:ty, model_exchange) => {
        $crate::__fmi3_common_exports!($model);
        const _: () = {
            use $crate::__abi as abi;
            use $crate::sys::*;
            use $crate::Call;
            // SAFETY (every body below): as in `__fmi3_common_exports!`.
            $crate::__fmi2_slave::__fmi2_exports! {
                unsafe fn fmi3InstantiateModelExchange(name: fmi3String, token: fmi3String, _resources: fmi3String,
                    _visible: fmi3Boolean, logging_on: fmi3Boolean, env: fmi3InstanceEnvironment,
                    log: fmi3LogMessageCallback) -> fmi3Instance {
                    abi::instantiate_model_exchange::<$model>(name, token, logging_on, env, log)
                } as fmi3InstantiateModelExchangeTYPE;
                unsafe fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
                    abi::exit_initialization_mode_me::<$model>(c)
                } as fmi3ExitInitializationModeTYPE;
                unsafe fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
                    abi::enter_event_mode::<$model>(c)
                } as fmi3EnterEventModeTYPE;
                unsafe fn fmi3UpdateDiscreteStates(c: fmi3Instance, update: *mut fmi3Boolean, terminate: *mut fmi3Boolean,
                    nominals: *mut fmi3Boolean, values: *mut fmi3Boolean, defined: *mut fmi3Boolean,
                    next: *mut fmi3Float64) -> fmi3Status {
                    abi::update_discrete_states::<$model>(c, [update, terminate, nominals, values, defined], next)
                } as fmi3UpdateDiscreteStatesTYPE;
                unsafe fn fmi3GetDirectionalDerivative(c: fmi3Instance, unknowns: *const fmi3ValueReference, nu: usize,
                    knowns: *const fmi3ValueReference, nk: usize, seed: *const fmi3Float64, ns: usize,
                    sensitivity: *mut fmi3Float64, nsens: usize) -> fmi3Status {
                    abi::get_directional_derivative::<$model>(c, (unknowns, nu), (knowns, nk), (seed, ns), (sensitivity, nsens))
                } as fmi3GetDirectionalDerivativeTYPE;
                unsafe fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status {
                    abi::enter_continuous_time_mode::<$model>(c)
                } as fmi3EnterContinuousTimeModeTYPE;
                unsafe fn fmi3CompletedIntegratorStep(c: fmi3Instance, _no_prior: fmi3Boolean, event: *mut fmi3Boolean,
                    term: *mut fmi3Boolean) -> fmi3Status {
                    abi::completed_integrator_step::<$model>(c, event, term)
                } as fmi3CompletedIntegratorStepTYPE;
                unsafe fn fmi3SetTime(c: fmi3Instance, t: fmi3Float64) -> fmi3Status {
                    abi::set_time::<$model>(c, t)
                } as fmi3SetTimeTYPE;
                unsafe fn fmi3SetContinuousStates(c: fmi3Instance, x: *const fmi3Float64, n: usize) -> fmi3Status {
                    abi::set_continuous_states::<$model>(c, x, n)
                } as fmi3SetContinuousStatesTYPE;
                unsafe fn fmi3GetContinuousStateDerivatives(c: fmi3Instance, dx: *mut fmi3Float64, n: usize) -> fmi3Status {
                    abi::fill::<$model>(c, Call::GetContinuousStateDerivatives, (dx, n))
                } as fmi3GetContinuousStateDerivativesTYPE;
                unsafe fn fmi3GetEventIndicators(c: fmi3Instance, z: *mut fmi3Float64, n: usize) -> fmi3Status {
                    abi::fill::<$model>(c, Call::GetEventIndicators, (z, n))
                } as fmi3GetEventIndicatorsTYPE;
                unsafe fn fmi3GetContinuousStates(c: fmi3Instance, x: *mut fmi3Float64, n: usize) -> fmi3Status {
                    abi::fill::<$model>(c, Call::GetContinuousStates, (x, n))
                } as fmi3GetContinuousStatesTYPE;
                unsafe fn fmi3GetNominalsOfContinuousStates(c: fmi3Instance, x: *mut fmi3Float64, n: usize) -> fmi3Status {
                    abi::fill::<$model>(c, Call::GetNominalsOfContinuousStates, (x, n))
                } as fmi3GetNominalsOfContinuousStatesTYPE;
                unsafe fn fmi3GetNumberOfEventIndicators(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                    abi::number_of::<$model>(c, Call::GetNumberOfEventIndicators, n)
                } as fmi3GetNumberOfEventIndicatorsTYPE;
                unsafe fn fmi3GetNumberOfContinuousStates(c: fmi3Instance, n: *mut usize) -> fmi3Status {
                    abi::number_of::<$model>(c, Call::GetNumberOfContinuousStates, n)
                } as fmi3GetNumberOfContinuousStatesTYPE;
            }
        };
    };
}

/// The functions of [`export_fmi3!`] that every FMU of the layer exports, whether or not it
/// has model exchange.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_common_exports {
    ($model:ty) => {
        const _: () = {
            use $crate::__abi as abi;
            use $crate::sys::*;
            use $crate::{Call, Type};

            $crate::__fmi2_slave::__fmi2_exports! {
                fn fmi3GetVersion() -> *const ::std::os::raw::c_char { abi::get_version() } as fmi3GetVersionTYPE;
            }

            // SAFETY (every body below): the master calls with the arguments the FMI 3.0 API
            // defines for the function, which is the contract of each `abi` function (module
            // `abi`, "Safety").
            $crate::__fmi2_slave::__fmi2_exports! {
                unsafe fn fmi3InstantiateCoSimulation(name: fmi3String, token: fmi3String, _resources: fmi3String,
                    _visible: fmi3Boolean, logging_on: fmi3Boolean, event_mode_used: fmi3Boolean, _early_return_allowed: fmi3Boolean,
                    _required: *const fmi3ValueReference, _n_required: usize, env: fmi3InstanceEnvironment,
                    log: fmi3LogMessageCallback, _intermediate: fmi3IntermediateUpdateCallback) -> fmi3Instance {
                    abi::instantiate_co_simulation::<$model>(name, token, logging_on, event_mode_used, env, log)
                } as fmi3InstantiateCoSimulationTYPE;
                unsafe fn fmi3InstantiateScheduledExecution(name: fmi3String, _token: fmi3String, _resources: fmi3String,
                    _visible: fmi3Boolean, _logging_on: fmi3Boolean, env: fmi3InstanceEnvironment,
                    log: fmi3LogMessageCallback, _clock: fmi3ClockUpdateCallback, _lock: fmi3LockPreemptionCallback,
                    _unlock: fmi3UnlockPreemptionCallback) -> fmi3Instance {
                    abi::instantiate_other::<$model>("fmi3InstantiateScheduledExecution", name, env, log)
                } as fmi3InstantiateScheduledExecutionTYPE;
                unsafe fn fmi3FreeInstance(c: fmi3Instance) -> () { abi::free_instance::<$model>(c) } as fmi3FreeInstanceTYPE;
                unsafe fn fmi3SetDebugLogging(c: fmi3Instance, on: fmi3Boolean, n: usize, cats: *const fmi3String) -> fmi3Status {
                    abi::set_debug_logging::<$model>(c, on, n, cats)
                } as fmi3SetDebugLoggingTYPE;
                unsafe fn fmi3EnterInitializationMode(c: fmi3Instance, _tol_defined: fmi3Boolean, _tol: fmi3Float64,
                    start: fmi3Float64, stop_defined: fmi3Boolean, stop: fmi3Float64) -> fmi3Status {
                    abi::enter_initialization_mode::<$model>(c, start, stop_defined, stop)
                } as fmi3EnterInitializationModeTYPE;
                unsafe fn fmi3Terminate(c: fmi3Instance) -> fmi3Status { abi::terminate::<$model>(c) } as fmi3TerminateTYPE;
                unsafe fn fmi3Reset(c: fmi3Instance) -> fmi3Status { abi::reset::<$model>(c) } as fmi3ResetTYPE;
                unsafe fn fmi3DoStep(c: fmi3Instance, t: fmi3Float64, h: fmi3Float64, _no_prior: fmi3Boolean,
                    event: *mut fmi3Boolean, terminate: *mut fmi3Boolean, early: *mut fmi3Boolean,
                    last: *mut fmi3Float64) -> fmi3Status {
                    abi::do_step::<$model>(c, t, h, (event, terminate, early, last))
                } as fmi3DoStepTYPE;
                unsafe fn fmi3GetString(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *mut fmi3String, _nv: usize) -> fmi3Status {
                    abi::no_values::<$model>(c, Type::String, true, (vr, n))
                } as fmi3GetStringTYPE;
                unsafe fn fmi3SetString(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _v: *const fmi3String, _nv: usize) -> fmi3Status {
                    abi::no_values::<$model>(c, Type::String, false, (vr, n))
                } as fmi3SetStringTYPE;
                unsafe fn fmi3GetBinary(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _sizes: *mut usize,
                    _v: *mut fmi3Binary, _nv: usize) -> fmi3Status {
                    abi::no_values::<$model>(c, Type::Binary, true, (vr, n))
                } as fmi3GetBinaryTYPE;
                unsafe fn fmi3SetBinary(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, _sizes: *const usize,
                    _v: *const fmi3Binary, _nv: usize) -> fmi3Status {
                    abi::no_values::<$model>(c, Type::Binary, false, (vr, n))
                } as fmi3SetBinaryTYPE;
            }

            $crate::__fmi2_slave::__fmu_state_exports! { $model; fmi3Instance, fmi3FMUState, fmi3Byte;
                fmi3GetFMUState as fmi3GetFMUStateTYPE, fmi3SetFMUState as fmi3SetFMUStateTYPE,
                fmi3FreeFMUState as fmi3FreeFMUStateTYPE,
                fmi3SerializedFMUStateSize as fmi3SerializedFMUStateSizeTYPE,
                fmi3SerializeFMUState as fmi3SerializeFMUStateTYPE,
                fmi3DeserializeFMUState as fmi3DeserializeFMUStateTYPE
            }

            $crate::__fmi3_value_exports! { $model;
                fmi3GetFloat32 as fmi3GetFloat32TYPE, fmi3SetFloat32 as fmi3SetFloat32TYPE: Float32, fmi3Float32, |x| x as f32, f64::from;
                fmi3GetFloat64 as fmi3GetFloat64TYPE, fmi3SetFloat64 as fmi3SetFloat64TYPE: Float64, fmi3Float64, |x| x, |x| x;
                fmi3GetInt8 as fmi3GetInt8TYPE, fmi3SetInt8 as fmi3SetInt8TYPE: Int8, fmi3Int8, |x| x as i8, f64::from;
                fmi3GetUInt8 as fmi3GetUInt8TYPE, fmi3SetUInt8 as fmi3SetUInt8TYPE: UInt8, fmi3UInt8, |x| x as u8, f64::from;
                fmi3GetInt16 as fmi3GetInt16TYPE, fmi3SetInt16 as fmi3SetInt16TYPE: Int16, fmi3Int16, |x| x as i16, f64::from;
                fmi3GetUInt16 as fmi3GetUInt16TYPE, fmi3SetUInt16 as fmi3SetUInt16TYPE: UInt16, fmi3UInt16, |x| x as u16, f64::from;
                fmi3GetInt32 as fmi3GetInt32TYPE, fmi3SetInt32 as fmi3SetInt32TYPE: Int32, fmi3Int32, |x| x as i32, f64::from;
                fmi3GetUInt32 as fmi3GetUInt32TYPE, fmi3SetUInt32 as fmi3SetUInt32TYPE: UInt32, fmi3UInt32, |x| x as u32, f64::from;
                // Enumerations: item values 1..n, exact in f64.
                fmi3GetInt64 as fmi3GetInt64TYPE, fmi3SetInt64 as fmi3SetInt64TYPE: Int64, fmi3Int64, |x| x as i64, |x| x as f64;
                fmi3GetUInt64 as fmi3GetUInt64TYPE, fmi3SetUInt64 as fmi3SetUInt64TYPE: UInt64, fmi3UInt64, |x| x as u64, |x| x as f64;
                fmi3GetBoolean as fmi3GetBooleanTYPE, fmi3SetBoolean as fmi3SetBooleanTYPE: Boolean, fmi3Boolean, |x| x != 0.0, |b| if b { 1.0 } else { 0.0 };
            }

            // Not offered: each answers fmi3Error and logs why (the `Call` table's reason).
            $crate::__fmi2_slave::__fmi2_exports! {
                unsafe fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::EnterStepMode)
                } as fmi3EnterStepModeTYPE;
                unsafe fn fmi3EvaluateDiscreteStates(c: fmi3Instance) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::EvaluateDiscreteStates)
                } as fmi3EvaluateDiscreteStatesTYPE;
                unsafe fn fmi3EnterConfigurationMode(c: fmi3Instance) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::EnterConfigurationMode)
                } as fmi3EnterConfigurationModeTYPE;
                unsafe fn fmi3ExitConfigurationMode(c: fmi3Instance) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::ExitConfigurationMode)
                } as fmi3ExitConfigurationModeTYPE;
                unsafe fn fmi3GetNumberOfVariableDependencies(c: fmi3Instance, _vr: fmi3ValueReference, _n: *mut usize) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::GetNumberOfVariableDependencies)
                } as fmi3GetNumberOfVariableDependenciesTYPE;
                unsafe fn fmi3GetVariableDependencies(c: fmi3Instance, _vr: fmi3ValueReference, _ei: *mut usize,
                    _ind: *mut fmi3ValueReference, _eii: *mut usize, _k: *mut fmi3DependencyKind, _n: usize) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::GetVariableDependencies)
                } as fmi3GetVariableDependenciesTYPE;
                unsafe fn fmi3GetAdjointDerivative(c: fmi3Instance, _u: *const fmi3ValueReference, _nu: usize,
                    _k: *const fmi3ValueReference, _nk: usize, _seed: *const fmi3Float64, _ns: usize,
                    _sens: *mut fmi3Float64, _nsens: usize) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::GetAdjointDerivative)
                } as fmi3GetAdjointDerivativeTYPE;
                unsafe fn fmi3GetOutputDerivatives(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize,
                    _o: *const fmi3Int32, _v: *mut fmi3Float64, _nv: usize) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::GetOutputDerivatives)
                } as fmi3GetOutputDerivativesTYPE;
                unsafe fn fmi3ActivateModelPartition(c: fmi3Instance, _clock: fmi3ValueReference, _t: fmi3Float64) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::ActivateModelPartition)
                } as fmi3ActivateModelPartitionTYPE;
                unsafe fn fmi3GetClock(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _v: *mut fmi3Clock) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::GetClock)
                } as fmi3GetClockTYPE;
                unsafe fn fmi3SetClock(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _v: *const fmi3Clock) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::SetClock)
                } as fmi3SetClockTYPE;
                unsafe fn fmi3GetIntervalDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize,
                    _i: *mut fmi3Float64, _q: *mut fmi3IntervalQualifier) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::GetIntervalDecimal)
                } as fmi3GetIntervalDecimalTYPE;
                unsafe fn fmi3GetIntervalFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize,
                    _counters: *mut fmi3UInt64, _r: *mut fmi3UInt64, _q: *mut fmi3IntervalQualifier) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::GetIntervalFraction)
                } as fmi3GetIntervalFractionTYPE;
                unsafe fn fmi3GetShiftDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _s: *mut fmi3Float64) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::GetShiftDecimal)
                } as fmi3GetShiftDecimalTYPE;
                unsafe fn fmi3GetShiftFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize,
                    _counters: *mut fmi3UInt64, _r: *mut fmi3UInt64) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::GetShiftFraction)
                } as fmi3GetShiftFractionTYPE;
                unsafe fn fmi3SetIntervalDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _i: *const fmi3Float64) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::SetIntervalDecimal)
                } as fmi3SetIntervalDecimalTYPE;
                unsafe fn fmi3SetIntervalFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize,
                    _counters: *const fmi3UInt64, _r: *const fmi3UInt64) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::SetIntervalFraction)
                } as fmi3SetIntervalFractionTYPE;
                unsafe fn fmi3SetShiftDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize, _s: *const fmi3Float64) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::SetShiftDecimal)
                } as fmi3SetShiftDecimalTYPE;
                unsafe fn fmi3SetShiftFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _n: usize,
                    _counters: *const fmi3UInt64, _r: *const fmi3UInt64) -> fmi3Status {
                    abi::unsupported::<$model>(c, Call::SetShiftFraction)
                } as fmi3SetShiftFractionTYPE;
            }

            // When the binary is unloaded, free the model description built in it (as the FMI
            // 2.0 binaries do, see fmi2-slave's export_fmi2!).
            #[cfg(target_os = "linux")]
            #[used]
            #[unsafe(link_section = ".fini_array")]
            static RELEASE_INFO: extern "C" fn() = {
                extern "C" fn release_info() {
                    if let Some(cell) = <$model as $crate::__fmi2_slave::Model>::info_cell() {
                        // SAFETY: the binary is being unloaded: no FMI call is running or will run
                        // on the code and data of this load, and no instance keeps a reference to
                        // the description across calls.
                        unsafe { cell.release() }
                    }
                }
                release_info
            };
        };
    };
}

/// The get and set functions of the numeric and Boolean types, which differ only in their
/// value type and its conversion to and from the model's f64 table.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_value_exports {
    ($model:ty; $($get:ident as $get_check:ident, $set:ident as $set_check:ident:
        $ty:ident, $c:ty, $to_c:expr, $from_c:expr;)*) => {
        // SAFETY (every body): as in `export_fmi3!`.
        $crate::__fmi2_slave::__fmi2_exports! {
            $(
                unsafe fn $get(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, v: *mut $c, nv: usize) -> fmi3Status {
                    $crate::__abi::get_values::<$model, $c>(c, $crate::Type::$ty, (vr, n), (v, nv), $to_c)
                } as $get_check;
                unsafe fn $set(c: fmi3Instance, vr: *const fmi3ValueReference, n: usize, v: *const $c, nv: usize) -> fmi3Status {
                    $crate::__abi::set_values::<$model, $c>(c, $crate::Type::$ty, (vr, n), (v, nv), $from_c)
                } as $set_check;
            )*
        }
    };
}
