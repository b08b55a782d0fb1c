//! The FMI 2.0 state machines of Co-Simulation and Model Exchange as the standard gives them
//! (sections 4.2.4 and 3.2.3, the tables of which function may be called in which state),
//! written here independently of the FMUs' own table, and the statuses each call may answer:
//! the fuzzer's model of what an instance must do. The instance's state is tracked as the set
//! of states it may be in (after fmi2SetFMUstate of bytes from anywhere it may be in any state
//! of its interface), narrowed by each answer.

/// The states of a Co-Simulation slave (stepInProgress and stepCanceled cannot occur: doStep
/// is synchronous) and of a Model Exchange model (EventMode, ContinuousTimeMode).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
    EventMode,
    ContinuousTimeMode,
}

pub const ALL: [State; 9] = [
    State::Instantiated,
    State::InitializationMode,
    State::StepComplete,
    State::StepFailed,
    State::Terminated,
    State::Error,
    State::Fatal,
    State::EventMode,
    State::ContinuousTimeMode,
];

/// A set of states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct States(pub u16);

impl States {
    pub const ANY: States = States(0x1ff);
    /// The states an instance of the interface can be in (`me`: Model Exchange).
    pub fn of_interface(me: bool) -> States {
        let common = [Instantiated, InitializationMode, Terminated, Error, Fatal];
        let own = if me { [EventMode, ContinuousTimeMode] } else { [StepComplete, StepFailed] };
        States(common.iter().chain(&own).fold(0, |m, &s| m | States::one(s).0))
    }
    pub fn one(s: State) -> States {
        States(1 << s as u16)
    }
    pub fn has(self, s: State) -> bool {
        self.0 & (1 << s as u16) != 0
    }
    pub fn and(self, o: States) -> States {
        States(self.0 & o.0)
    }
    pub fn iter(self) -> impl Iterator<Item = State> {
        ALL.into_iter().filter(move |&s| self.has(s))
    }
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
}

/// The calls the machine knows (those of [`crate::ops::Op`] that reach an instance).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    Get,
    Set,
    SetDiscrete,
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
    Status,
    // Model Exchange
    SetTime,
    SetContinuousStates,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
}

use State::*;

/// Whether the standard allows `call` in state `s` of an instance of Co-Simulation or (`me`)
/// Model Exchange (FMI 2.0, 4.2.4 and 3.2.3; "set" of an input or a tunable parameter: which
/// variables may be set is the FMU's to check). `Set` is fmi2SetReal; `SetDiscrete` the
/// Integer, Boolean and String setters (not in ContinuousTimeMode).
pub fn allowed(call: Call, s: State, me: bool) -> bool {
    let (i, im, sc, sf, t, e) =
        (s == Instantiated, s == InitializationMode, s == StepComplete, s == StepFailed, s == Terminated, s == Error);
    let (em, ct) = (s == EventMode, s == ContinuousTimeMode);
    let (cs_only, me_only) = (!me, me);
    match call {
        Call::SetDebugLogging | Call::Reset => i | im | sc | sf | t | e | em | ct,
        Call::SetupExperiment | Call::EnterInitializationMode => i,
        Call::ExitInitializationMode => im,
        Call::Terminate => sc | sf | em | ct,
        Call::Get | Call::GetDirectionalDerivative => im | sc | sf | t | e | em | ct,
        Call::Set => i | im | sc | em | ct,
        Call::SetDiscrete => i | im | sc | em,
        Call::GetFMUstate
        | Call::SetFMUstate
        | Call::FreeFMUstate
        | Call::SerializedFMUstateSize
        | Call::SerializeFMUstate
        | Call::DeSerializeFMUstate => i | im | sc | sf | t | e | em | ct,
        Call::SetRealInputDerivatives => cs_only && (i | im | sc),
        Call::GetRealOutputDerivatives => cs_only && (sc | sf | t | e),
        Call::DoStep => cs_only && sc,
        Call::CancelStep => false,
        Call::Status => cs_only && (sc | sf | t),
        Call::EnterEventMode | Call::SetTime => me_only && (em | ct),
        Call::NewDiscreteStates | Call::EnterContinuousTimeMode => me_only && em,
        Call::CompletedIntegratorStep | Call::SetContinuousStates => me_only && ct,
        Call::GetDerivatives => me_only && (em | ct | t | e),
        Call::GetEventIndicators | Call::GetContinuousStates => me_only && (im | em | ct | t | e),
        Call::GetNominalsOfContinuousStates => me_only && (i | em | ct | t | e),
    }
}

/// The state after `call` answered `status` in state `s`, `None` if the standard does not
/// allow that answer there. `restored` is the set of states a successful fmi2SetFMUstate
/// restores. fmi2Pending (no asynchronous step) and fmi2Fatal (these FMUs never lose an
/// instance) are never allowed.
pub fn next(call: Call, s: State, status: i32, restored: States, me: bool) -> Option<States> {
    const OK: i32 = 0;
    const WARNING: i32 = 1;
    const DISCARD: i32 = 2;
    const ERROR: i32 = 3;
    if !allowed(call, s, me) {
        // A call out of order is an error; Fatal stays Fatal.
        return (status == ERROR).then(|| States::one(if s == Fatal { Fatal } else { Error }));
    }
    match status {
        ERROR => Some(States::one(Error)),
        OK | WARNING => Some(match call {
            Call::EnterInitializationMode => States::one(InitializationMode),
            Call::ExitInitializationMode if me => States::one(EventMode),
            Call::ExitInitializationMode | Call::DoStep => States::one(StepComplete),
            Call::EnterEventMode => States::one(EventMode),
            Call::EnterContinuousTimeMode => States::one(ContinuousTimeMode),
            Call::Terminate => States::one(Terminated),
            Call::Reset => States::one(Instantiated),
            Call::SetFMUstate => restored,
            _ => States::one(s),
        }),
        DISCARD => match call {
            Call::DoStep => Some(States::one(StepFailed)),
            Call::Status => Some(States::one(s)),
            // Model Exchange: the master retries with a smaller step (FMI 2.0, 2.1.3).
            Call::Set
            | Call::SetDiscrete
            | Call::SetContinuousStates
            | Call::Get
            | Call::GetDerivatives
            | Call::GetContinuousStates
            | Call::GetEventIndicators
                if me =>
            {
                Some(States::one(s))
            }
            _ => None,
        },
        _ => None,
    }
}

/// The states after `call` answered `status` from any of `from` (on an instance of Model
/// Exchange if `me`); empty if no state of `from` allows that answer.
pub fn after(call: Call, from: States, status: i32, restored: States, me: bool) -> States {
    let to = States(from.iter().filter_map(|s| next(call, s, status, restored, me)).fold(0, |a, b| a | b.0));
    to.and(States::of_interface(me))
}
