//! The table of the 34 FMI 2.0 functions a Co-Simulation FMU exports (fmi2FunctionTypes.h:
//! the common functions and the Co-Simulation ones), filled by `dlsym` from a loaded shared
//! library or, at compile time, from the statically linked functions of an FMU crate
//! ([`static_functions!`]). Either way each field has the C signature of the standard, written
//! with the C types of `hydroarm_fmi_export::types`.
#![allow(non_snake_case)]
use crate::Error;
use hydroarm_fmi_export::types::*;

/// `fmi2GetTypesPlatform`, `fmi2GetVersion`.
pub type GetStringFn = unsafe extern "C" fn() -> *const fmi2Char;
/// `fmi2SetDebugLogging(c, loggingOn, nCategories, categories[])`.
pub type SetDebugLoggingFn = unsafe extern "C" fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
/// `fmi2Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation, functions, visible, loggingOn)`.
pub type InstantiateFn = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
/// `fmi2FreeInstance(c)`.
pub type FreeInstanceFn = unsafe extern "C" fn(fmi2Component);
/// `fmi2SetupExperiment(c, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime)`.
pub type SetupExperimentFn =
    unsafe extern "C" fn(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) -> fmi2Status;
/// `fmi2EnterInitializationMode`, `fmi2ExitInitializationMode`, `fmi2Terminate`, `fmi2Reset`,
/// `fmi2CancelStep`: the component alone.
pub type ComponentFn = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
/// `fmi2Get<Type>(c, vr[], nvr, value[])`.
pub type GetFn<T> = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut T) -> fmi2Status;
/// `fmi2Set<Type>(c, vr[], nvr, value[])`.
pub type SetFn<T> = unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const T) -> fmi2Status;
/// `fmi2GetFMUstate(c, &state)`, `fmi2FreeFMUstate(c, &state)`.
pub type StateRefFn = unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
/// `fmi2SetFMUstate(c, state)`.
pub type SetStateFn = unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
/// `fmi2SerializedFMUstateSize(c, state, &size)`.
pub type StateSizeFn = unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
/// `fmi2SerializeFMUstate(c, state, bytes[], size)`.
pub type SerializeFn = unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
/// `fmi2DeSerializeFMUstate(c, bytes[], size, &state)`.
pub type DeserializeFn = unsafe extern "C" fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
/// `fmi2GetDirectionalDerivative(c, vUnknown_ref[], nUnknown, vKnown_ref[], nKnown, dvKnown[], dvUnknown[])`.
pub type DirectionalDerivativeFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2ValueReference,
    usize,
    *const fmi2Real,
    *mut fmi2Real,
) -> fmi2Status;
/// `fmi2SetRealInputDerivatives(c, vr[], nvr, order[], value[])`.
pub type SetInputDerivativesFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Integer,
    *const fmi2Real,
) -> fmi2Status;
/// `fmi2GetRealOutputDerivatives(c, vr[], nvr, order[], value[])`.
pub type GetOutputDerivativesFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Integer,
    *mut fmi2Real,
) -> fmi2Status;
/// `fmi2DoStep(c, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint)`.
pub type DoStepFn = unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
/// `fmi2Get<Type>Status(c, kind, &value)`.
pub type StatusFn<T> = unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut T) -> fmi2Status;

/// Declares the table once: the struct, the symbol names and the `dlsym` loader.
macro_rules! table {
    ($($name:ident: $ty:ty,)*) => {
        /// The 34 functions of an FMI 2.0 Co-Simulation FMU, named as in the standard.
        #[derive(Debug, Clone, Copy)]
        pub struct Fmi2Functions {
            $(pub $name: $ty,)*
        }

        impl Fmi2Functions {
            /// The exported symbol names, in the order of the standard's header.
            pub const NAMES: &[&str] = &[$(stringify!($name)),*];

            /// Every function of the table from `library`; an error names the first missing one.
            ///
            /// # Safety
            /// Each symbol of that name in `library` must have the standard's signature (the
            /// table's field type): that is what exporting an FMI 2.0 function means.
            pub unsafe fn from_library(library: &libloading::Library) -> Result<Self, Error> {
                Ok(Fmi2Functions {
                    $($name: {
                        // SAFETY: the caller guarantees the signature; the pointer is copied out of
                        // the `Symbol` and stays valid while `library` is loaded (the `Fmu` keeps it).
                        let symbol = unsafe { library.get::<$ty>(concat!(stringify!($name), "\0").as_bytes()) };
                        *symbol.map_err(|e| Error::Library(format!("{}: {e}", stringify!($name))))?
                    },)*
                })
            }
        }
    };
}

table! {
    fmi2GetTypesPlatform: GetStringFn,
    fmi2GetVersion: GetStringFn,
    fmi2SetDebugLogging: SetDebugLoggingFn,
    fmi2Instantiate: InstantiateFn,
    fmi2FreeInstance: FreeInstanceFn,
    fmi2SetupExperiment: SetupExperimentFn,
    fmi2EnterInitializationMode: ComponentFn,
    fmi2ExitInitializationMode: ComponentFn,
    fmi2Terminate: ComponentFn,
    fmi2Reset: ComponentFn,
    fmi2GetReal: GetFn<fmi2Real>,
    fmi2GetInteger: GetFn<fmi2Integer>,
    fmi2GetBoolean: GetFn<fmi2Boolean>,
    fmi2GetString: GetFn<fmi2String>,
    fmi2SetReal: SetFn<fmi2Real>,
    fmi2SetInteger: SetFn<fmi2Integer>,
    fmi2SetBoolean: SetFn<fmi2Boolean>,
    fmi2SetString: SetFn<fmi2String>,
    fmi2GetFMUstate: StateRefFn,
    fmi2SetFMUstate: SetStateFn,
    fmi2FreeFMUstate: StateRefFn,
    fmi2SerializedFMUstateSize: StateSizeFn,
    fmi2SerializeFMUstate: SerializeFn,
    fmi2DeSerializeFMUstate: DeserializeFn,
    fmi2GetDirectionalDerivative: DirectionalDerivativeFn,
    fmi2SetRealInputDerivatives: SetInputDerivativesFn,
    fmi2GetRealOutputDerivatives: GetOutputDerivativesFn,
    fmi2DoStep: DoStepFn,
    fmi2CancelStep: ComponentFn,
    fmi2GetStatus: StatusFn<fmi2Status>,
    fmi2GetRealStatus: StatusFn<fmi2Real>,
    fmi2GetIntegerStatus: StatusFn<fmi2Integer>,
    fmi2GetBooleanStatus: StatusFn<fmi2Boolean>,
    fmi2GetStringStatus: StatusFn<fmi2String>,
}

/// The [`Fmi2Functions`] of an FMU crate linked into this binary, from the module that holds
/// its exported `fmi2*` functions, e.g. `static_functions!(hydroarm_plant::fmi2_abi)`. Every
/// field is the function item itself, so a function missing from the module or with another
/// signature than the standard's fails to compile. (Only one FMU crate can be linked into one
/// binary: they all export the same `fmi2*` symbols.)
#[macro_export]
macro_rules! static_functions {
    ($($module:ident)::+) => {
        $crate::Fmi2Functions {
            fmi2GetTypesPlatform: $($module)::+::fmi2GetTypesPlatform,
            fmi2GetVersion: $($module)::+::fmi2GetVersion,
            fmi2SetDebugLogging: $($module)::+::fmi2SetDebugLogging,
            fmi2Instantiate: $($module)::+::fmi2Instantiate,
            fmi2FreeInstance: $($module)::+::fmi2FreeInstance,
            fmi2SetupExperiment: $($module)::+::fmi2SetupExperiment,
            fmi2EnterInitializationMode: $($module)::+::fmi2EnterInitializationMode,
            fmi2ExitInitializationMode: $($module)::+::fmi2ExitInitializationMode,
            fmi2Terminate: $($module)::+::fmi2Terminate,
            fmi2Reset: $($module)::+::fmi2Reset,
            fmi2GetReal: $($module)::+::fmi2GetReal,
            fmi2GetInteger: $($module)::+::fmi2GetInteger,
            fmi2GetBoolean: $($module)::+::fmi2GetBoolean,
            fmi2GetString: $($module)::+::fmi2GetString,
            fmi2SetReal: $($module)::+::fmi2SetReal,
            fmi2SetInteger: $($module)::+::fmi2SetInteger,
            fmi2SetBoolean: $($module)::+::fmi2SetBoolean,
            fmi2SetString: $($module)::+::fmi2SetString,
            fmi2GetFMUstate: $($module)::+::fmi2GetFMUstate,
            fmi2SetFMUstate: $($module)::+::fmi2SetFMUstate,
            fmi2FreeFMUstate: $($module)::+::fmi2FreeFMUstate,
            fmi2SerializedFMUstateSize: $($module)::+::fmi2SerializedFMUstateSize,
            fmi2SerializeFMUstate: $($module)::+::fmi2SerializeFMUstate,
            fmi2DeSerializeFMUstate: $($module)::+::fmi2DeSerializeFMUstate,
            fmi2GetDirectionalDerivative: $($module)::+::fmi2GetDirectionalDerivative,
            fmi2SetRealInputDerivatives: $($module)::+::fmi2SetRealInputDerivatives,
            fmi2GetRealOutputDerivatives: $($module)::+::fmi2GetRealOutputDerivatives,
            fmi2DoStep: $($module)::+::fmi2DoStep,
            fmi2CancelStep: $($module)::+::fmi2CancelStep,
            fmi2GetStatus: $($module)::+::fmi2GetStatus,
            fmi2GetRealStatus: $($module)::+::fmi2GetRealStatus,
            fmi2GetIntegerStatus: $($module)::+::fmi2GetIntegerStatus,
            fmi2GetBooleanStatus: $($module)::+::fmi2GetBooleanStatus,
            fmi2GetStringStatus: $($module)::+::fmi2GetStringStatus,
        }
    };
}
