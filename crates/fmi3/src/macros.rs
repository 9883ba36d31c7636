//! [`export_fmi3!`]: the 75 exported C functions of an FMI 3.0 Co-Simulation FMU (all of
//! the standard's: the Model Exchange and Scheduled Execution ones refuse the call), as one-line adapters over the generic
//! bodies of [`crate::glue`], each checked against its typedef in `fmi3.h`.

/// Exports the FMI 3.0 Co-Simulation API of the slave type `$slave` (an implementation of
/// [`fmi2::Slave`], e.g. `fmi2::Store<MyModel>`) from the calling crate, which must be a
/// `cdylib`. Use it once per FMU (and not beside `fmi2::export_fmi2!` in the same crate).
///
/// Every function is `unsafe extern "C"` with the standard's contract (valid pointers from
/// this FMU, arrays of the stated length, one thread per instance at a time); the bodies
/// check what can be checked and never let a panic cross the boundary.
#[macro_export]
macro_rules! export_fmi3 {
    ($slave:ty) => {
        /// The FMI 3.0 exports of this FMU (written by `fmi3::export_fmi3!`).
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
        pub mod fmi3_exports {
            use super::*;
            use $crate::ffi::*;
            use $crate::glue;
            use $crate::state_machine::Call;
            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const ::std::ffi::c_char {
                glue::version()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(
                c: fmi3Instance,
                on: fmi3Boolean,
                n: usize,
                cats: *const fmi3String,
            ) -> fmi3Status {
                unsafe { glue::set_debug_logging::<$slave>(c, on, n, cats) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(
                _name: fmi3String,
                _token: fmi3String,
                _res: fmi3String,
                _visible: fmi3Boolean,
                _on: fmi3Boolean,
                env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback,
            ) -> fmi3Instance {
                glue::instantiate_unsupported(
                    Call::InstantiateModelExchange,
                    "Model Exchange",
                    env,
                    log,
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
                name: fmi3String,
                token: fmi3String,
                res: fmi3String,
                _visible: fmi3Boolean,
                on: fmi3Boolean,
                event_mode_used: fmi3Boolean,
                _early_return_allowed: fmi3Boolean,
                required: *const fmi3ValueReference,
                n_required: usize,
                env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback,
                _intermediate_update: fmi3IntermediateUpdateCallback,
            ) -> fmi3Instance {
                unsafe {
                    glue::instantiate_co_simulation::<$slave>(
                        name,
                        token,
                        res,
                        on,
                        event_mode_used,
                        required,
                        n_required,
                        env,
                        log,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
                _name: fmi3String,
                _token: fmi3String,
                _res: fmi3String,
                _visible: fmi3Boolean,
                _on: fmi3Boolean,
                env: fmi3InstanceEnvironment,
                log: fmi3LogMessageCallback,
                _clock_update: fmi3ClockUpdateCallback,
                _lock: fmi3LockPreemptionCallback,
                _unlock: fmi3UnlockPreemptionCallback,
            ) -> fmi3Instance {
                glue::instantiate_unsupported(
                    Call::InstantiateScheduledExecution,
                    "Scheduled Execution",
                    env,
                    log,
                )
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
                unsafe { glue::free_instance::<$slave>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(
                c: fmi3Instance,
                tol_def: fmi3Boolean,
                tol: fmi3Float64,
                start: fmi3Float64,
                stop_def: fmi3Boolean,
                stop: fmi3Float64,
            ) -> fmi3Status {
                unsafe {
                    glue::enter_initialization_mode::<$slave>(
                        c, tol_def, tol, start, stop_def, stop,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
                unsafe { glue::exit_initialization_mode::<$slave>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
                unsafe { glue::terminate::<$slave>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
                unsafe { glue::reset::<$slave>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                v: *mut fmi3Float64,
                nv: usize,
            ) -> fmi3Status {
                unsafe { glue::get_float64::<$slave>(c, vr, nvr, v, nv) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                v: *const fmi3Float64,
                nv: usize,
            ) -> fmi3Status {
                unsafe { glue::set_float64::<$slave>(c, vr, nvr, v, nv) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                v: *mut fmi3Int32,
                nv: usize,
            ) -> fmi3Status {
                unsafe { glue::get_int32::<$slave>(c, vr, nvr, v, nv) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                v: *const fmi3Int32,
                nv: usize,
            ) -> fmi3Status {
                unsafe { glue::set_int32::<$slave>(c, vr, nvr, v, nv) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBoolean(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                v: *mut fmi3Boolean,
                nv: usize,
            ) -> fmi3Status {
                unsafe { glue::get_boolean::<$slave>(c, vr, nvr, v, nv) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBoolean(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                v: *const fmi3Boolean,
                nv: usize,
            ) -> fmi3Status {
                unsafe { glue::set_boolean::<$slave>(c, vr, nvr, v, nv) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *mut fmi3Float32,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::GetFloat32, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *const fmi3Float32,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::SetFloat32, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt8(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *mut fmi3Int8,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::GetInt8, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt8(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *const fmi3Int8,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::SetInt8, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt8(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *mut fmi3UInt8,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::GetUInt8, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt8(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *const fmi3UInt8,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::SetUInt8, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt16(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *mut fmi3Int16,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::GetInt16, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt16(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *const fmi3Int16,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::SetInt16, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt16(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *mut fmi3UInt16,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::GetUInt16, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt16(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *const fmi3UInt16,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::SetUInt16, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *mut fmi3UInt32,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::GetUInt32, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt32(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *const fmi3UInt32,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::SetUInt32, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *mut fmi3Int64,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::GetInt64, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *const fmi3Int64,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::SetInt64, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *mut fmi3UInt64,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::GetUInt64, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt64(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *const fmi3UInt64,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::SetUInt64, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetString(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *mut fmi3String,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::GetString, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetString(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _v: *const fmi3String,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::SetString, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _sizes: *mut usize,
                _v: *mut fmi3Binary,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::GetBinary, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(
                c: fmi3Instance,
                vr: *const fmi3ValueReference,
                nvr: usize,
                _sizes: *const usize,
                _v: *const fmi3Binary,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::absent_type::<$slave>(c, Call::SetBinary, vr, nvr) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetClock(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _v: *mut fmi3Clock,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::GetClock) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetClock(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _v: *const fmi3Clock,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::SetClock) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
                c: fmi3Instance,
                _vr: fmi3ValueReference,
                _n: *mut usize,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::GetNumberOfVariableDependencies) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(
                c: fmi3Instance,
                _dependent: fmi3ValueReference,
                _element_of_dependent: *mut usize,
                _independents: *mut fmi3ValueReference,
                _element_of_independents: *mut usize,
                _kinds: *mut fmi3DependencyKind,
                _n: usize,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::GetVariableDependencies) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(
                c: fmi3Instance,
                s: *mut fmi3FMUState,
            ) -> fmi3Status {
                unsafe { glue::get_fmu_state::<$slave>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(
                c: fmi3Instance,
                s: fmi3FMUState,
            ) -> fmi3Status {
                unsafe { glue::set_fmu_state::<$slave>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(
                c: fmi3Instance,
                s: *mut fmi3FMUState,
            ) -> fmi3Status {
                unsafe { glue::free_fmu_state::<$slave>(c, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
                c: fmi3Instance,
                s: fmi3FMUState,
                size: *mut usize,
            ) -> fmi3Status {
                unsafe { glue::serialized_fmu_state_size::<$slave>(c, s, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(
                c: fmi3Instance,
                s: fmi3FMUState,
                b: *mut fmi3Byte,
                size: usize,
            ) -> fmi3Status {
                unsafe { glue::serialize_fmu_state::<$slave>(c, s, b, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(
                c: fmi3Instance,
                b: *const fmi3Byte,
                size: usize,
                s: *mut fmi3FMUState,
            ) -> fmi3Status {
                unsafe { glue::deserialize_fmu_state::<$slave>(c, b, size, s) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
                c: fmi3Instance,
                u: *const fmi3ValueReference,
                nu: usize,
                k: *const fmi3ValueReference,
                nk: usize,
                seed: *const fmi3Float64,
                nseed: usize,
                sens: *mut fmi3Float64,
                nsens: usize,
            ) -> fmi3Status {
                unsafe {
                    glue::get_directional_derivative::<$slave>(
                        c, u, nu, k, nk, seed, nseed, sens, nsens,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(
                c: fmi3Instance,
                _u: *const fmi3ValueReference,
                _nu: usize,
                _k: *const fmi3ValueReference,
                _nk: usize,
                _seed: *const fmi3Float64,
                _nseed: usize,
                _sens: *mut fmi3Float64,
                _nsens: usize,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::GetAdjointDerivative) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::EnterEventMode) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: fmi3Instance) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::EnterConfigurationMode) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: fmi3Instance) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::ExitConfigurationMode) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: fmi3Instance) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::EvaluateDiscreteStates) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _intervals: *mut fmi3Float64,
                _qualifiers: *mut fmi3IntervalQualifier,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::GetIntervalDecimal) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalFraction(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _counters: *mut fmi3UInt64,
                _resolutions: *mut fmi3UInt64,
                _qualifiers: *mut fmi3IntervalQualifier,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::GetIntervalFraction) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftDecimal(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _shifts: *mut fmi3Float64,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::GetShiftDecimal) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftFraction(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _counters: *mut fmi3UInt64,
                _resolutions: *mut fmi3UInt64,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::GetShiftFraction) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _intervals: *const fmi3Float64,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::SetIntervalDecimal) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalFraction(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _counters: *const fmi3UInt64,
                _resolutions: *const fmi3UInt64,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::SetIntervalFraction) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftDecimal(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _shifts: *const fmi3Float64,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::SetShiftDecimal) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftFraction(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _counters: *const fmi3UInt64,
                _resolutions: *const fmi3UInt64,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::SetShiftFraction) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
                c: fmi3Instance,
                _need_update: *mut fmi3Boolean,
                _terminate: *mut fmi3Boolean,
                _nominals_changed: *mut fmi3Boolean,
                _values_changed: *mut fmi3Boolean,
                _next_defined: *mut fmi3Boolean,
                _next: *mut fmi3Float64,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::UpdateDiscreteStates) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status {
                // Legal in Event Mode only, which this FMU never enters: the table refuses it.
                unsafe { glue::unsupported::<$slave>(c, Call::EnterStepMode) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(
                c: fmi3Instance,
                _vr: *const fmi3ValueReference,
                _nvr: usize,
                _orders: *const fmi3Int32,
                _v: *mut fmi3Float64,
                _nv: usize,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::GetOutputDerivatives) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(
                c: fmi3Instance,
                t: fmi3Float64,
                h: fmi3Float64,
                _no_prior: fmi3Boolean,
                event: *mut fmi3Boolean,
                terminate: *mut fmi3Boolean,
                early: *mut fmi3Boolean,
                last: *mut fmi3Float64,
            ) -> fmi3Status {
                unsafe { glue::do_step::<$slave>(c, t, h, event, terminate, early, last) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::EnterContinuousTimeMode) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
                c: fmi3Instance,
                _no_prior: fmi3Boolean,
                _enter_event_mode: *mut fmi3Boolean,
                _terminate: *mut fmi3Boolean,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::CompletedIntegratorStep) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetTime(c: fmi3Instance, _t: fmi3Float64) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::SetTime) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetContinuousStates(
                c: fmi3Instance,
                _x: *const fmi3Float64,
                _n: usize,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::SetContinuousStates) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
                c: fmi3Instance,
                _v: *mut fmi3Float64,
                _n: usize,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::GetContinuousStateDerivatives) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetEventIndicators(
                c: fmi3Instance,
                _v: *mut fmi3Float64,
                _n: usize,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::GetEventIndicators) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStates(
                c: fmi3Instance,
                _v: *mut fmi3Float64,
                _n: usize,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::GetContinuousStates) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
                c: fmi3Instance,
                _v: *mut fmi3Float64,
                _n: usize,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::GetNominalsOfContinuousStates) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
                c: fmi3Instance,
                _n: *mut usize,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::GetNumberOfEventIndicators) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
                c: fmi3Instance,
                _n: *mut usize,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::GetNumberOfContinuousStates) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(
                c: fmi3Instance,
                _clock: fmi3ValueReference,
                _t: fmi3Float64,
            ) -> fmi3Status {
                unsafe { glue::unsupported::<$slave>(c, Call::ActivateModelPartition) }
            }

            const _: fmi3GetVersionTYPE = Some(fmi3GetVersion);
            const _: fmi3SetDebugLoggingTYPE = Some(fmi3SetDebugLogging);
            const _: fmi3InstantiateModelExchangeTYPE = Some(fmi3InstantiateModelExchange);
            const _: fmi3InstantiateCoSimulationTYPE = Some(fmi3InstantiateCoSimulation);
            const _: fmi3InstantiateScheduledExecutionTYPE =
                Some(fmi3InstantiateScheduledExecution);
            const _: fmi3FreeInstanceTYPE = Some(fmi3FreeInstance);
            const _: fmi3EnterInitializationModeTYPE = Some(fmi3EnterInitializationMode);
            const _: fmi3ExitInitializationModeTYPE = Some(fmi3ExitInitializationMode);
            const _: fmi3EnterEventModeTYPE = Some(fmi3EnterEventMode);
            const _: fmi3TerminateTYPE = Some(fmi3Terminate);
            const _: fmi3ResetTYPE = Some(fmi3Reset);
            const _: fmi3GetFloat32TYPE = Some(fmi3GetFloat32);
            const _: fmi3GetFloat64TYPE = Some(fmi3GetFloat64);
            const _: fmi3GetInt8TYPE = Some(fmi3GetInt8);
            const _: fmi3GetUInt8TYPE = Some(fmi3GetUInt8);
            const _: fmi3GetInt16TYPE = Some(fmi3GetInt16);
            const _: fmi3GetUInt16TYPE = Some(fmi3GetUInt16);
            const _: fmi3GetInt32TYPE = Some(fmi3GetInt32);
            const _: fmi3GetUInt32TYPE = Some(fmi3GetUInt32);
            const _: fmi3GetInt64TYPE = Some(fmi3GetInt64);
            const _: fmi3GetUInt64TYPE = Some(fmi3GetUInt64);
            const _: fmi3GetBooleanTYPE = Some(fmi3GetBoolean);
            const _: fmi3GetStringTYPE = Some(fmi3GetString);
            const _: fmi3GetBinaryTYPE = Some(fmi3GetBinary);
            const _: fmi3GetClockTYPE = Some(fmi3GetClock);
            const _: fmi3SetFloat32TYPE = Some(fmi3SetFloat32);
            const _: fmi3SetFloat64TYPE = Some(fmi3SetFloat64);
            const _: fmi3SetInt8TYPE = Some(fmi3SetInt8);
            const _: fmi3SetUInt8TYPE = Some(fmi3SetUInt8);
            const _: fmi3SetInt16TYPE = Some(fmi3SetInt16);
            const _: fmi3SetUInt16TYPE = Some(fmi3SetUInt16);
            const _: fmi3SetInt32TYPE = Some(fmi3SetInt32);
            const _: fmi3SetUInt32TYPE = Some(fmi3SetUInt32);
            const _: fmi3SetInt64TYPE = Some(fmi3SetInt64);
            const _: fmi3SetUInt64TYPE = Some(fmi3SetUInt64);
            const _: fmi3SetBooleanTYPE = Some(fmi3SetBoolean);
            const _: fmi3SetStringTYPE = Some(fmi3SetString);
            const _: fmi3SetBinaryTYPE = Some(fmi3SetBinary);
            const _: fmi3SetClockTYPE = Some(fmi3SetClock);
            const _: fmi3GetNumberOfVariableDependenciesTYPE =
                Some(fmi3GetNumberOfVariableDependencies);
            const _: fmi3GetVariableDependenciesTYPE = Some(fmi3GetVariableDependencies);
            const _: fmi3GetFMUStateTYPE = Some(fmi3GetFMUState);
            const _: fmi3SetFMUStateTYPE = Some(fmi3SetFMUState);
            const _: fmi3FreeFMUStateTYPE = Some(fmi3FreeFMUState);
            const _: fmi3SerializedFMUStateSizeTYPE = Some(fmi3SerializedFMUStateSize);
            const _: fmi3SerializeFMUStateTYPE = Some(fmi3SerializeFMUState);
            const _: fmi3DeserializeFMUStateTYPE = Some(fmi3DeserializeFMUState);
            const _: fmi3GetDirectionalDerivativeTYPE = Some(fmi3GetDirectionalDerivative);
            const _: fmi3GetAdjointDerivativeTYPE = Some(fmi3GetAdjointDerivative);
            const _: fmi3EnterConfigurationModeTYPE = Some(fmi3EnterConfigurationMode);
            const _: fmi3ExitConfigurationModeTYPE = Some(fmi3ExitConfigurationMode);
            const _: fmi3GetIntervalDecimalTYPE = Some(fmi3GetIntervalDecimal);
            const _: fmi3GetIntervalFractionTYPE = Some(fmi3GetIntervalFraction);
            const _: fmi3GetShiftDecimalTYPE = Some(fmi3GetShiftDecimal);
            const _: fmi3GetShiftFractionTYPE = Some(fmi3GetShiftFraction);
            const _: fmi3SetIntervalDecimalTYPE = Some(fmi3SetIntervalDecimal);
            const _: fmi3SetIntervalFractionTYPE = Some(fmi3SetIntervalFraction);
            const _: fmi3SetShiftDecimalTYPE = Some(fmi3SetShiftDecimal);
            const _: fmi3SetShiftFractionTYPE = Some(fmi3SetShiftFraction);
            const _: fmi3EvaluateDiscreteStatesTYPE = Some(fmi3EvaluateDiscreteStates);
            const _: fmi3UpdateDiscreteStatesTYPE = Some(fmi3UpdateDiscreteStates);
            const _: fmi3EnterStepModeTYPE = Some(fmi3EnterStepMode);
            const _: fmi3GetOutputDerivativesTYPE = Some(fmi3GetOutputDerivatives);
            const _: fmi3DoStepTYPE = Some(fmi3DoStep);
            const _: fmi3EnterContinuousTimeModeTYPE = Some(fmi3EnterContinuousTimeMode);
            const _: fmi3CompletedIntegratorStepTYPE = Some(fmi3CompletedIntegratorStep);
            const _: fmi3SetTimeTYPE = Some(fmi3SetTime);
            const _: fmi3SetContinuousStatesTYPE = Some(fmi3SetContinuousStates);
            const _: fmi3GetContinuousStateDerivativesTYPE =
                Some(fmi3GetContinuousStateDerivatives);
            const _: fmi3GetEventIndicatorsTYPE = Some(fmi3GetEventIndicators);
            const _: fmi3GetContinuousStatesTYPE = Some(fmi3GetContinuousStates);
            const _: fmi3GetNominalsOfContinuousStatesTYPE =
                Some(fmi3GetNominalsOfContinuousStates);
            const _: fmi3GetNumberOfEventIndicatorsTYPE = Some(fmi3GetNumberOfEventIndicators);
            const _: fmi3GetNumberOfContinuousStatesTYPE = Some(fmi3GetNumberOfContinuousStates);
            const _: fmi3ActivateModelPartitionTYPE = Some(fmi3ActivateModelPartition);
        }
    };
}
