//! The FMI 2.0 Co-Simulation instance state machine (standard section 4.2.4) and the table of
//! the calls allowed in each state (the same table the FMI Reference FMUs enforce).
//! stepInProgress / stepCanceled never occur: doStep is synchronous (canRunAsynchronuously=false).

/// State of one instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MachineState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
}

impl MachineState {
    /// This state's bit in the masks of [`Call`] (and of the per-variable settable states).
    pub(crate) const fn bit(self) -> u16 {
        match self {
            MachineState::Instantiated => 1 << 0,
            MachineState::InitializationMode => 1 << 1,
            MachineState::StepComplete => 1 << 2,
            MachineState::StepFailed => 1 << 3,
            MachineState::Terminated => 1 << 4,
            MachineState::Error => 1 << 5,
            MachineState::Fatal => 1 << 6,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            MachineState::Instantiated => "Instantiated",
            MachineState::InitializationMode => "InitializationMode",
            MachineState::StepComplete => "StepComplete",
            MachineState::StepFailed => "StepFailed",
            MachineState::Terminated => "Terminated",
            MachineState::Error => "Error",
            MachineState::Fatal => "Fatal",
        }
    }
    pub(crate) fn to_u8(self) -> u8 {
        self.bit().trailing_zeros() as u8
    }
    pub(crate) fn from_u8(x: u8) -> Option<Self> {
        ALL.iter().copied().find(|s| s.to_u8() == x)
    }
}

pub const ALL: [MachineState; 7] = [
    MachineState::Instantiated,
    MachineState::InitializationMode,
    MachineState::StepComplete,
    MachineState::StepFailed,
    MachineState::Terminated,
    MachineState::Error,
    MachineState::Fatal,
];

/// The FMI functions that take an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

const I: u16 = MachineState::Instantiated.bit();
const IM: u16 = MachineState::InitializationMode.bit();
const SC: u16 = MachineState::StepComplete.bit();
const SF: u16 = MachineState::StepFailed.bit();
const T: u16 = MachineState::Terminated.bit();
const E: u16 = MachineState::Error.bit();

impl Call {
    pub fn name(self) -> &'static str {
        match self {
            Call::SetDebugLogging => "fmi2SetDebugLogging",
            Call::FreeInstance => "fmi2FreeInstance",
            Call::SetupExperiment => "fmi2SetupExperiment",
            Call::EnterInitializationMode => "fmi2EnterInitializationMode",
            Call::ExitInitializationMode => "fmi2ExitInitializationMode",
            Call::Terminate => "fmi2Terminate",
            Call::Reset => "fmi2Reset",
            Call::GetReal => "fmi2GetReal",
            Call::GetInteger => "fmi2GetInteger",
            Call::GetBoolean => "fmi2GetBoolean",
            Call::GetString => "fmi2GetString",
            Call::SetReal => "fmi2SetReal",
            Call::SetInteger => "fmi2SetInteger",
            Call::SetBoolean => "fmi2SetBoolean",
            Call::SetString => "fmi2SetString",
            Call::GetFMUstate => "fmi2GetFMUstate",
            Call::SetFMUstate => "fmi2SetFMUstate",
            Call::FreeFMUstate => "fmi2FreeFMUstate",
            Call::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            Call::SerializeFMUstate => "fmi2SerializeFMUstate",
            Call::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            Call::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Call::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Call::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Call::DoStep => "fmi2DoStep",
            Call::CancelStep => "fmi2CancelStep",
            Call::GetStatus => "fmi2GetStatus",
            Call::GetRealStatus => "fmi2GetRealStatus",
            Call::GetIntegerStatus => "fmi2GetIntegerStatus",
            Call::GetBooleanStatus => "fmi2GetBooleanStatus",
            Call::GetStringStatus => "fmi2GetStringStatus",
        }
    }

    /// The states in which the call is allowed (bit mask over [`MachineState`]).
    const fn mask(self) -> u16 {
        match self {
            Call::SetDebugLogging => I | IM | SC | SF | T | E,
            Call::FreeInstance | Call::Reset => I | IM | SC | SF | T | E,
            Call::SetupExperiment | Call::EnterInitializationMode => I,
            Call::ExitInitializationMode => IM,
            Call::Terminate => SC | SF,
            Call::GetReal | Call::GetInteger | Call::GetBoolean | Call::GetString => IM | SC | SF | T | E,
            // Per-variable rules (causality/variability/initial) are checked on top of this.
            Call::SetReal | Call::SetInteger | Call::SetBoolean | Call::SetString => I | IM | SC,
            Call::GetFMUstate
            | Call::SetFMUstate
            | Call::FreeFMUstate
            | Call::SerializedFMUstateSize
            | Call::SerializeFMUstate
            | Call::DeSerializeFMUstate => I | IM | SC | SF | T | E,
            Call::GetDirectionalDerivative => IM | SC | SF | T | E,
            Call::SetRealInputDerivatives => I | IM | SC,
            Call::GetRealOutputDerivatives => SC | SF | T | E,
            Call::DoStep => SC,
            // Only meaningful in stepInProgress, which never occurs here.
            Call::CancelStep => 0,
            Call::GetStatus
            | Call::GetRealStatus
            | Call::GetIntegerStatus
            | Call::GetBooleanStatus
            | Call::GetStringStatus => SC | SF | T,
        }
    }

    /// Whether the call is allowed in `state`.
    pub fn allowed_in(self, state: MachineState) -> bool {
        self.mask() & state.bit() != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use MachineState as S;

    #[test]
    fn table_matches_the_standard() {
        // Spot checks of the FMI 2.0 CS state table.
        assert!(Call::DoStep.allowed_in(S::StepComplete));
        for s in [S::Instantiated, S::InitializationMode, S::StepFailed, S::Terminated, S::Error, S::Fatal] {
            assert!(!Call::DoStep.allowed_in(s), "{s:?}");
        }
        assert!(Call::SetupExperiment.allowed_in(S::Instantiated));
        assert!(!Call::SetupExperiment.allowed_in(S::InitializationMode));
        assert!(!Call::GetReal.allowed_in(S::Instantiated));
        assert!(Call::GetReal.allowed_in(S::Error));
        assert!(!Call::SetReal.allowed_in(S::Terminated));
        assert!(Call::Terminate.allowed_in(S::StepFailed));
        assert!(!Call::Terminate.allowed_in(S::Instantiated));
        assert!(Call::SetFMUstate.allowed_in(S::Error));
        for c in [Call::FreeInstance, Call::Reset, Call::GetReal, Call::SetFMUstate, Call::SetDebugLogging] {
            assert!(!c.allowed_in(S::Fatal), "{c:?}");
        }
        assert!(!Call::CancelStep.allowed_in(S::StepComplete));
    }

    #[test]
    fn state_codes_round_trip() {
        for s in ALL {
            assert_eq!(S::from_u8(s.to_u8()), Some(s));
        }
        assert_eq!(S::from_u8(200), None);
    }
}
