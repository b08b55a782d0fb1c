//! Compile-time checks against the standard's header (through `fmi-sys`'s bindgen bindings of
//! fmi2FunctionTypes.h), any mismatch fails to compile: every field of the host's function
//! table `hydroarm_fmi_host::Fmi2Functions` and the C types of `hydroarm_fmi_export::types`.
//! The functions every FMU crate exports are checked against that table in turn, also at compile
//! time, wherever a test builds the table from them (`static_functions!(crate::fmi2_abi)`, in
//! the C-ABI tests of the oscillator, the plant and the controller): header = table = exports.
//! (The FMU crates are not linked here: their cdylib+rlib outputs have no hash in their file
//! names, so this crate, built in the workspace's target directory with other features, would
//! pick up the workspace's build of them.) `fmi-sys` is a dev-dependency of this crate only,
//! never linked into an FMU or the master.
use fmi_sys::fmi2 as h;
use hydroarm_fmi_host::Fmi2Functions;

/// Each field of the table returned as the header's function type.
macro_rules! check_table {
    ($($ty:ident = $fun:ident),* $(,)?) => {
        $(
            #[allow(dead_code, non_snake_case)]
            fn $fun(t: &Fmi2Functions) -> h::$ty {
                Some(t.$fun)
            }
        )*
        /// The number of fields checked.
        const N_CHECKED: usize = [$(stringify!($fun)),*].len() + 1; // + fmi2Instantiate below
    };
}

check_table!(
    fmi2GetTypesPlatformTYPE = fmi2GetTypesPlatform,
    fmi2GetVersionTYPE = fmi2GetVersion,
    fmi2SetDebugLoggingTYPE = fmi2SetDebugLogging,
    fmi2FreeInstanceTYPE = fmi2FreeInstance,
    fmi2SetupExperimentTYPE = fmi2SetupExperiment,
    fmi2EnterInitializationModeTYPE = fmi2EnterInitializationMode,
    fmi2ExitInitializationModeTYPE = fmi2ExitInitializationMode,
    fmi2TerminateTYPE = fmi2Terminate,
    fmi2ResetTYPE = fmi2Reset,
    fmi2GetRealTYPE = fmi2GetReal,
    fmi2GetIntegerTYPE = fmi2GetInteger,
    fmi2GetBooleanTYPE = fmi2GetBoolean,
    fmi2GetStringTYPE = fmi2GetString,
    fmi2SetRealTYPE = fmi2SetReal,
    fmi2SetIntegerTYPE = fmi2SetInteger,
    fmi2SetBooleanTYPE = fmi2SetBoolean,
    fmi2SetStringTYPE = fmi2SetString,
    fmi2GetFMUstateTYPE = fmi2GetFMUstate,
    fmi2SetFMUstateTYPE = fmi2SetFMUstate,
    fmi2FreeFMUstateTYPE = fmi2FreeFMUstate,
    fmi2SerializedFMUstateSizeTYPE = fmi2SerializedFMUstateSize,
    fmi2SerializeFMUstateTYPE = fmi2SerializeFMUstate,
    fmi2DeSerializeFMUstateTYPE = fmi2DeSerializeFMUstate,
    fmi2GetDirectionalDerivativeTYPE = fmi2GetDirectionalDerivative,
    fmi2SetRealInputDerivativesTYPE = fmi2SetRealInputDerivatives,
    fmi2GetRealOutputDerivativesTYPE = fmi2GetRealOutputDerivatives,
    fmi2DoStepTYPE = fmi2DoStep,
    fmi2CancelStepTYPE = fmi2CancelStep,
    fmi2GetStatusTYPE = fmi2GetStatus,
    fmi2GetRealStatusTYPE = fmi2GetRealStatus,
    fmi2GetIntegerStatusTYPE = fmi2GetIntegerStatus,
    fmi2GetBooleanStatusTYPE = fmi2GetBooleanStatus,
    fmi2GetStringStatusTYPE = fmi2GetStringStatus,
);

// fmi2Instantiate takes the callback struct, a nominal type: check every other parameter
// against the header's types, and the struct field by field (types below, layout after).
#[allow(dead_code)]
fn instantiate(
    t: &Fmi2Functions,
) -> unsafe extern "C" fn(
    h::fmi2String,
    h::fmi2Type,
    h::fmi2String,
    h::fmi2String,
    *const hydroarm_fmi_export::types::fmi2CallbackFunctions,
    h::fmi2Boolean,
    h::fmi2Boolean,
) -> h::fmi2Component {
    t.fmi2Instantiate
}

#[allow(dead_code)]
fn callback_field_types_match(o: hydroarm_fmi_export::types::fmi2CallbackFunctions) -> h::fmi2CallbackFunctions {
    h::fmi2CallbackFunctions {
        logger: o.logger,
        allocateMemory: o.allocateMemory,
        freeMemory: o.freeMemory,
        stepFinished: o.stepFinished,
        componentEnvironment: o.componentEnvironment,
    }
}

// Model Exchange's fmi2NewDiscreteStates fills an fmi2EventInfo: the same fields and types.
#[allow(dead_code)]
fn event_info_field_types_match(o: hydroarm_fmi_export::types::fmi2EventInfo) -> h::fmi2EventInfo {
    h::fmi2EventInfo {
        newDiscreteStatesNeeded: o.newDiscreteStatesNeeded,
        terminateSimulation: o.terminateSimulation,
        nominalsOfContinuousStatesChanged: o.nominalsOfContinuousStatesChanged,
        valuesOfContinuousStatesChanged: o.valuesOfContinuousStatesChanged,
        nextEventTimeDefined: o.nextEventTimeDefined,
        nextEventTime: o.nextEventTime,
    }
}

// Same layout and same constants as the header.
const _: () = {
    use hydroarm_fmi_export::types as t;
    assert!(std::mem::size_of::<t::fmi2CallbackFunctions>() == std::mem::size_of::<h::fmi2CallbackFunctions>());
    assert!(std::mem::align_of::<t::fmi2CallbackFunctions>() == std::mem::align_of::<h::fmi2CallbackFunctions>());
    assert!(
        t::fmi2OK == h::fmi2Status_fmi2OK
            && t::fmi2Error == h::fmi2Status_fmi2Error
            && t::fmi2Discard == h::fmi2Status_fmi2Discard
    );
    assert!(
        t::fmi2Warning == h::fmi2Status_fmi2Warning
            && t::fmi2Fatal == h::fmi2Status_fmi2Fatal
            && t::fmi2Pending == h::fmi2Status_fmi2Pending
    );
    assert!(t::fmi2CoSimulation == h::fmi2Type_fmi2CoSimulation);
    assert!(t::fmi2ModelExchange == h::fmi2Type_fmi2ModelExchange);
    assert!(std::mem::size_of::<t::fmi2EventInfo>() == std::mem::size_of::<h::fmi2EventInfo>());
    assert!(std::mem::align_of::<t::fmi2EventInfo>() == std::mem::align_of::<h::fmi2EventInfo>());
    assert!(
        t::fmi2LastSuccessfulTime == h::fmi2StatusKind_fmi2LastSuccessfulTime
            && t::fmi2Terminated == h::fmi2StatusKind_fmi2Terminated
    );
};

#[test]
fn all_34_functions_are_checked() {
    assert_eq!(N_CHECKED, 34);
    assert_eq!(Fmi2Functions::NAMES.len(), 34);
}

#[test]
fn callback_struct_fields_line_up() {
    // A logger placed in our struct is read back from the header's struct at the same offset.
    let ours = hydroarm_fmi_export::types::fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: 0x1234usize as *mut std::ffi::c_void,
    };
    // SAFETY: identical size and alignment asserted above; all fields are pointers.
    let theirs: h::fmi2CallbackFunctions = unsafe { std::mem::transmute(ours) };
    assert_eq!(theirs.componentEnvironment as usize, 0x1234);
}
