//! The `extern "C"` symbols of an FMU ([`export_fmi2!`](crate::export_fmi2)), one line
//! each, and the artifact function the packager reads modelDescription.xml through.
#![allow(clippy::missing_safety_doc)]
use super::{panic_text, slice_mut};
use crate::model::FmuModel;
use std::ffi::c_char;
use std::panic::catch_unwind;

/// Artifact `kind` of model `M` as text: 0 = modelDescription.xml, 1 = documentation/index.html;
/// a generation failure gives `"ERROR: <message>"`. Copies at most `len - 1` bytes and a NUL
/// into `buf` (if non-NULL, `len > 0`) and returns the full length in bytes (without NUL).
/// Exported by [`export_fmi2!`] as `hydroarm_fmi_artifact` so the packager reads the text from
/// the very library it packages (two FMU rlibs cannot be linked into one binary: their
/// unprefixed `fmi2*` symbols would clash).
pub unsafe fn artifact<M: FmuModel>(kind: std::ffi::c_int, buf: *mut c_char, len: usize) -> usize {
    let text = catch_unwind(|| {
        let r = match kind {
            0 => crate::description::model_description_xml::<M>(),
            1 => crate::description::documentation_html::<M>(),
            k => Err(format!("unknown artifact kind {k}")),
        };
        r.unwrap_or_else(|e| format!("ERROR: {e}"))
    })
    .unwrap_or_else(|p| format!("ERROR: panic: {}", panic_text(&*p)));
    if let Some(out) = unsafe { slice_mut(buf as *mut u8, len) } {
        if !out.is_empty() {
            let n = text.len().min(out.len() - 1);
            out[..n].copy_from_slice(&text.as_bytes()[..n]);
            out[n] = 0;
        }
    }
    text.len()
}

/// Emit the 34 FMI 2.0 common + Co-Simulation functions for `$model` (a type implementing
/// [`FmuModel`]) as `#[no_mangle] extern "C"` symbols, plus `model_description()`,
/// `documentation_html()` and `MODEL_IDENTIFIER`-style accessors for the packager.
/// `export_fmi2!(Model, model_exchange)` adds the 10 Model Exchange functions (for a model
/// whose [`crate::ModelInfo::model_exchange`] is true). Invoke once, at the root of the FMU
/// crate (a `cdylib` + `rlib`).
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty, model_exchange) => {
        $crate::export_fmi2!($model);

        /// The Model Exchange functions of fmi2Functions.h.
        #[allow(non_snake_case, clippy::missing_safety_doc)]
        pub mod fmi2_me_abi {
            use super::*;
            use $crate::abi as a;
            use $crate::types::*;
            type M = $model;

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                unsafe { a::enter_event_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(c: fmi2Component, e: *mut fmi2EventInfo) -> fmi2Status {
                unsafe { a::new_discrete_states::<M>(c, e) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                unsafe { a::enter_continuous_time_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                no_prior: fmi2Boolean,
                enter_event_mode: *mut fmi2Boolean,
                terminate: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { a::completed_integrator_step::<M>(c, no_prior, enter_event_mode, terminate) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, t: fmi2Real) -> fmi2Status {
                unsafe { a::set_time::<M>(c, t) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetContinuousStates(
                c: fmi2Component,
                x: *const fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                unsafe { a::set_continuous_states::<M>(c, x, nx) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDerivatives(c: fmi2Component, dx: *mut fmi2Real, nx: usize) -> fmi2Status {
                unsafe { a::get_derivatives::<M>(c, dx, nx) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetEventIndicators(
                c: fmi2Component,
                z: *mut fmi2Real,
                ni: usize,
            ) -> fmi2Status {
                unsafe { a::get_event_indicators::<M>(c, z, ni) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                unsafe { a::get_continuous_states::<M>(c, x, nx) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                unsafe { a::get_nominals_of_continuous_states::<M>(c, x, nx) }
            }
        }
    };
    ($model:ty) => {
        /// modelDescription.xml of this FMU, generated from its variable table.
        pub fn model_description() -> ::std::result::Result<::std::string::String, ::std::string::String> {
            $crate::description::model_description_xml::<$model>()
        }
        /// documentation/index.html of this FMU.
        pub fn documentation_html() -> ::std::result::Result<::std::string::String, ::std::string::String> {
            $crate::description::documentation_html::<$model>()
        }
        /// The README's variable table of this FMU (markdown, one row per declaration).
        pub fn markdown_table() -> ::std::result::Result<::std::string::String, ::std::string::String> {
            $crate::description::markdown_table::<$model>()
        }
        /// The model identifier (= shared library name).
        pub fn model_identifier() -> &'static str {
            <$model as $crate::FmuModel>::info().model_identifier
        }

        #[allow(non_snake_case, clippy::missing_safety_doc)]
        pub mod fmi2_abi {
            use super::*;
            use $crate::abi as a;
            use $crate::types::*;
            type M = $model;

            /// modelDescription.xml (kind 0) / documentation (kind 1) for the packager.
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn hydroarm_fmi_artifact(
                kind: ::std::ffi::c_int,
                buf: *mut fmi2Char,
                len: usize,
            ) -> usize {
                unsafe { a::artifact::<M>(kind, buf, len) }
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const fmi2Char {
                a::get_types_platform()
            }
            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> *const fmi2Char {
                a::get_version()
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                on: fmi2Boolean,
                n: usize,
                cats: *const fmi2String,
            ) -> fmi2Status {
                unsafe { a::set_debug_logging::<M>(c, on, n, cats) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String,
                ty: fmi2Type,
                guid: fmi2String,
                res: fmi2String,
                f: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                log: fmi2Boolean,
            ) -> fmi2Component {
                // The variable table and GUID, functions of the declarations alone, built at
                // the first call and shared (read-only) by every instance of the process.
                static SHARED: $crate::Shared<M> = $crate::Shared::new();
                unsafe { a::instantiate::<M>(name, ty, guid, res, f, visible, log, &SHARED) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                unsafe { a::free_instance::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                tol_def: fmi2Boolean,
                tol: fmi2Real,
                start: fmi2Real,
                stop_def: fmi2Boolean,
                stop: fmi2Real,
            ) -> fmi2Status {
                unsafe { a::setup_experiment::<M>(c, tol_def, tol, start, stop_def, stop) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { a::enter_initialization_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { a::exit_initialization_mode::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                unsafe { a::terminate::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                unsafe { a::reset::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { a::get_real::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { a::get_integer::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { a::get_boolean::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { a::get_string::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { a::set_real::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Integer,
            ) -> fmi2Status {
                unsafe { a::set_integer::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2Boolean,
            ) -> fmi2Status {
                unsafe { a::set_boolean::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                v: *const fmi2String,
            ) -> fmi2Status {
                unsafe { a::set_string::<M>(c, vr, n, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { a::get_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status {
                unsafe { a::set_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { a::free_fmu_state::<M>(c, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                s: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                unsafe { a::serialized_fmu_state_size::<M>(c, s, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                s: fmi2FMUstate,
                b: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                unsafe { a::serialize_fmu_state::<M>(c, s, b, size) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                b: *const fmi2Byte,
                size: usize,
                s: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { a::deserialize_fmu_state::<M>(c, b, size, s) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                u: *const fmi2ValueReference,
                nu: usize,
                z: *const fmi2ValueReference,
                nz: usize,
                dv: *const fmi2Real,
                dz: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { a::get_directional_derivative::<M>(c, u, nu, z, nz, dv, dz) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                o: *const fmi2Integer,
                v: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { a::set_real_input_derivatives::<M>(c, vr, n, o, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                n: usize,
                o: *const fmi2Integer,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { a::get_real_output_derivatives::<M>(c, vr, n, o, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                t: fmi2Real,
                h: fmi2Real,
                no_prior: fmi2Boolean,
            ) -> fmi2Status {
                unsafe { a::do_step::<M>(c, t, h, no_prior) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                unsafe { a::cancel_step::<M>(c) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Status,
            ) -> fmi2Status {
                unsafe { a::get_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { a::get_real_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { a::get_integer_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { a::get_boolean_status::<M>(c, k, v) }
            }
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                k: fmi2StatusKind,
                v: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { a::get_string_status::<M>(c, k, v) }
            }
        }
    };
}
