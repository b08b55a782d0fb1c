//! The FMI 2.0 instance state machines of Co-Simulation (standard section 4.2.4) and Model
//! Exchange (section 3.2.3) and the table of the calls allowed in each state (the same table
//! the FMI Reference FMUs enforce: one mask per call over the states of both machines).
//! stepInProgress / stepCanceled never occur: doStep is synchronous (canRunAsynchronuously=false).
//! A call of one interface only ([`Call::interface`]) is refused on an instance of the other.

/// The interface an instance was instantiated for (`fmuType` of fmi2Instantiate).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    ModelExchange,
    CoSimulation,
}

impl Interface {
    pub fn name(self) -> &'static str {
        match self {
            Interface::ModelExchange => "Model Exchange",
            Interface::CoSimulation => "Co-Simulation",
        }
    }
}

/// State of one instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MachineState {
    Instantiated,
    InitializationMode,
    /// Co-Simulation only.
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
    /// Model Exchange only.
    EventMode,
    ContinuousTimeMode,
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
            MachineState::EventMode => 1 << 7,
            MachineState::ContinuousTimeMode => 1 << 8,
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
            MachineState::EventMode => "EventMode",
            MachineState::ContinuousTimeMode => "ContinuousTimeMode",
        }
    }
    pub(crate) fn to_u8(self) -> u8 {
        self.bit().trailing_zeros() as u8
    }
    pub(crate) fn from_u8(x: u8) -> Option<Self> {
        ALL.iter().copied().find(|s| s.to_u8() == x)
    }
    /// Whether an instance of `interface` can be in this state.
    pub fn occurs_in(self, interface: Interface) -> bool {
        match self {
            MachineState::StepComplete | MachineState::StepFailed => interface == Interface::CoSimulation,
            MachineState::EventMode | MachineState::ContinuousTimeMode => interface == Interface::ModelExchange,
            _ => true,
        }
    }
}

pub const ALL: [MachineState; 9] = [
    MachineState::Instantiated,
    MachineState::InitializationMode,
    MachineState::StepComplete,
    MachineState::StepFailed,
    MachineState::Terminated,
    MachineState::Error,
    MachineState::Fatal,
    MachineState::EventMode,
    MachineState::ContinuousTimeMode,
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
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
}

const I: u16 = MachineState::Instantiated.bit();
const IM: u16 = MachineState::InitializationMode.bit();
const SC: u16 = MachineState::StepComplete.bit();
const SF: u16 = MachineState::StepFailed.bit();
const T: u16 = MachineState::Terminated.bit();
const E: u16 = MachineState::Error.bit();
const EM: u16 = MachineState::EventMode.bit();
const CT: u16 = MachineState::ContinuousTimeMode.bit();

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
            Call::EnterEventMode => "fmi2EnterEventMode",
            Call::NewDiscreteStates => "fmi2NewDiscreteStates",
            Call::EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
            Call::CompletedIntegratorStep => "fmi2CompletedIntegratorStep",
            Call::SetTime => "fmi2SetTime",
            Call::SetContinuousStates => "fmi2SetContinuousStates",
            Call::GetDerivatives => "fmi2GetDerivatives",
            Call::GetEventIndicators => "fmi2GetEventIndicators",
            Call::GetContinuousStates => "fmi2GetContinuousStates",
            Call::GetNominalsOfContinuousStates => "fmi2GetNominalsOfContinuousStates",
        }
    }

    /// The interface the call belongs to, if only one: the Co-Simulation and the Model
    /// Exchange functions of fmi2Functions.h (the others are common to both).
    pub const fn interface(self) -> Option<Interface> {
        match self {
            Call::SetRealInputDerivatives
            | Call::GetRealOutputDerivatives
            | Call::DoStep
            | Call::CancelStep
            | Call::GetStatus
            | Call::GetRealStatus
            | Call::GetIntegerStatus
            | Call::GetBooleanStatus
            | Call::GetStringStatus => Some(Interface::CoSimulation),
            Call::EnterEventMode
            | Call::NewDiscreteStates
            | Call::EnterContinuousTimeMode
            | Call::CompletedIntegratorStep
            | Call::SetTime
            | Call::SetContinuousStates
            | Call::GetDerivatives
            | Call::GetEventIndicators
            | Call::GetContinuousStates
            | Call::GetNominalsOfContinuousStates => Some(Interface::ModelExchange),
            _ => None,
        }
    }

    /// The states in which the call is allowed (bit mask over [`MachineState`]; an instance
    /// is only ever in the states of its interface, [`MachineState::occurs_in`]).
    const fn mask(self) -> u16 {
        match self {
            Call::SetDebugLogging => I | IM | SC | SF | T | E | EM | CT,
            Call::FreeInstance | Call::Reset => I | IM | SC | SF | T | E | EM | CT,
            Call::SetupExperiment | Call::EnterInitializationMode => I,
            Call::ExitInitializationMode => IM,
            Call::Terminate => SC | SF | EM | CT,
            Call::GetReal | Call::GetInteger | Call::GetBoolean | Call::GetString => IM | SC | SF | T | E | EM | CT,
            // Per-variable rules (causality/variability/initial) are checked on top of this:
            // in ContinuousTimeMode only continuous Real inputs.
            Call::SetReal => I | IM | SC | EM | CT,
            Call::SetInteger | Call::SetBoolean | Call::SetString => I | IM | SC | EM,
            Call::GetFMUstate
            | Call::SetFMUstate
            | Call::FreeFMUstate
            | Call::SerializedFMUstateSize
            | Call::SerializeFMUstate
            | Call::DeSerializeFMUstate => I | IM | SC | SF | T | E | EM | CT,
            Call::GetDirectionalDerivative => IM | SC | SF | T | E | EM | CT,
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
            Call::EnterEventMode => EM | CT,
            Call::NewDiscreteStates | Call::EnterContinuousTimeMode => EM,
            Call::CompletedIntegratorStep | Call::SetContinuousStates => CT,
            Call::SetTime => EM | CT,
            Call::GetDerivatives => EM | CT | T | E,
            Call::GetEventIndicators | Call::GetContinuousStates => IM | EM | CT | T | E,
            Call::GetNominalsOfContinuousStates => I | EM | CT | T | E,
        }
    }

    /// Whether the call is allowed in `state` (of an instance of its interface).
    pub fn allowed_in(self, state: MachineState) -> bool {
        self.mask() & state.bit() != 0
    }

    /// Whether the call is allowed on an instance of `interface` in `state`: the call is of
    /// that interface (or common) and allowed in the state. With `self` known at compile time
    /// (every FMI function passes its own) this is one comparison and one mask test.
    #[inline(always)]
    pub fn allowed(self, interface: Interface, state: MachineState) -> bool {
        match self.interface() {
            Some(i) if i as u8 != interface as u8 => false,
            _ => self.allowed_in(state),
        }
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

    /// The allowed states of every call, written out from the tables of the standard (FMI 2.0
    /// sections 3.2.3 and 4.2.4), per interface: Instantiated, InitializationMode, EventMode,
    /// ContinuousTimeMode, StepComplete, StepFailed, Terminated, Error (Fatal: nothing). The
    /// `match` is exhaustive, so a call added without its row does not compile.
    fn standard(call: Call, iface: Interface) -> &'static [&'static str] {
        let me = iface == Interface::ModelExchange;
        let (cs_only, me_only): (&[&str], &[&str]) = match call {
            Call::SetDebugLogging | Call::FreeInstance | Call::Reset => {
                (&["I", "IM", "SC", "SF", "T", "E"], &["I", "IM", "EM", "CT", "T", "E"])
            }
            Call::SetupExperiment | Call::EnterInitializationMode => (&["I"], &["I"]),
            Call::ExitInitializationMode => (&["IM"], &["IM"]),
            Call::Terminate => (&["SC", "SF"], &["EM", "CT"]),
            Call::GetReal | Call::GetInteger | Call::GetBoolean | Call::GetString => {
                (&["IM", "SC", "SF", "T", "E"], &["IM", "EM", "CT", "T", "E"])
            }
            Call::SetReal => (&["I", "IM", "SC"], &["I", "IM", "EM", "CT"]),
            Call::SetInteger | Call::SetBoolean | Call::SetString => (&["I", "IM", "SC"], &["I", "IM", "EM"]),
            Call::GetFMUstate
            | Call::SetFMUstate
            | Call::FreeFMUstate
            | Call::SerializedFMUstateSize
            | Call::SerializeFMUstate
            | Call::DeSerializeFMUstate => (&["I", "IM", "SC", "SF", "T", "E"], &["I", "IM", "EM", "CT", "T", "E"]),
            Call::GetDirectionalDerivative => (&["IM", "SC", "SF", "T", "E"], &["IM", "EM", "CT", "T", "E"]),
            Call::SetRealInputDerivatives => (&["I", "IM", "SC"], &[]),
            Call::GetRealOutputDerivatives => (&["SC", "SF", "T", "E"], &[]),
            Call::DoStep => (&["SC"], &[]),
            Call::CancelStep => (&[], &[]),
            Call::GetStatus
            | Call::GetRealStatus
            | Call::GetIntegerStatus
            | Call::GetBooleanStatus
            | Call::GetStringStatus => (&["SC", "SF", "T"], &[]),
            Call::EnterEventMode | Call::SetTime => (&[], &["EM", "CT"]),
            Call::NewDiscreteStates | Call::EnterContinuousTimeMode => (&[], &["EM"]),
            Call::CompletedIntegratorStep | Call::SetContinuousStates => (&[], &["CT"]),
            Call::GetDerivatives => (&[], &["EM", "CT", "T", "E"]),
            Call::GetEventIndicators | Call::GetContinuousStates => (&[], &["IM", "EM", "CT", "T", "E"]),
            Call::GetNominalsOfContinuousStates => (&[], &["I", "EM", "CT", "T", "E"]),
        };
        if me {
            me_only
        } else {
            cs_only
        }
    }

    fn short(s: MachineState) -> &'static str {
        match s {
            S::Instantiated => "I",
            S::InitializationMode => "IM",
            S::StepComplete => "SC",
            S::StepFailed => "SF",
            S::Terminated => "T",
            S::Error => "E",
            S::Fatal => "F",
            S::EventMode => "EM",
            S::ContinuousTimeMode => "CT",
        }
    }

    /// Every call in every state of both interfaces against the standard's tables; a call of
    /// the other interface is refused in every state.
    #[test]
    fn every_call_in_every_state() {
        use Call as C;
        let calls = [
            C::SetDebugLogging,
            C::FreeInstance,
            C::SetupExperiment,
            C::EnterInitializationMode,
            C::ExitInitializationMode,
            C::Terminate,
            C::Reset,
            C::GetReal,
            C::GetInteger,
            C::GetBoolean,
            C::GetString,
            C::SetReal,
            C::SetInteger,
            C::SetBoolean,
            C::SetString,
            C::GetFMUstate,
            C::SetFMUstate,
            C::FreeFMUstate,
            C::SerializedFMUstateSize,
            C::SerializeFMUstate,
            C::DeSerializeFMUstate,
            C::GetDirectionalDerivative,
            C::SetRealInputDerivatives,
            C::GetRealOutputDerivatives,
            C::DoStep,
            C::CancelStep,
            C::GetStatus,
            C::GetRealStatus,
            C::GetIntegerStatus,
            C::GetBooleanStatus,
            C::GetStringStatus,
            C::EnterEventMode,
            C::NewDiscreteStates,
            C::EnterContinuousTimeMode,
            C::CompletedIntegratorStep,
            C::SetTime,
            C::SetContinuousStates,
            C::GetDerivatives,
            C::GetEventIndicators,
            C::GetContinuousStates,
            C::GetNominalsOfContinuousStates,
        ];
        let mut names: Vec<&str> = calls.iter().map(|c| c.name()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), calls.len(), "every call once");
        for c in calls {
            for iface in [Interface::CoSimulation, Interface::ModelExchange] {
                let want = standard(c, iface);
                for s in ALL.into_iter().filter(|s| s.occurs_in(iface)) {
                    assert_eq!(c.allowed(iface, s), want.contains(&short(s)), "{} in {s:?} ({iface:?})", c.name());
                }
                if c.interface().is_some_and(|i| i != iface) {
                    assert!(want.is_empty(), "{}", c.name());
                    assert!(ALL.iter().all(|&s| !c.allowed(iface, s)), "{} on {iface:?}", c.name());
                }
            }
        }
        for s in ALL {
            let both = [Interface::CoSimulation, Interface::ModelExchange].iter().filter(|&&i| s.occurs_in(i)).count();
            assert_eq!(both == 2, !matches!(s, S::StepComplete | S::StepFailed | S::EventMode | S::ContinuousTimeMode));
        }
    }

    #[test]
    fn state_codes_round_trip() {
        for s in ALL {
            assert_eq!(S::from_u8(s.to_u8()), Some(s));
        }
        assert_eq!(S::from_u8(200), None);
    }
}
