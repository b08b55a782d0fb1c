//! The FMI 2.0 Co-Simulation state machine as the standard gives it (section 4.2.4, the
//! table of which function may be called in which state), written here independently of the
//! FMUs' own table, and the statuses each call may answer: the fuzzer's model of what an
//! instance must do. The instance's state is tracked as the set of states it may be in
//! (after fmi2SetFMUstate of bytes from anywhere it may be in any), narrowed by each answer.

/// The states of a Co-Simulation slave (stepInProgress and stepCanceled cannot occur: doStep
/// is synchronous).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
}

pub const ALL: [State; 7] = [
    State::Instantiated,
    State::InitializationMode,
    State::StepComplete,
    State::StepFailed,
    State::Terminated,
    State::Error,
    State::Fatal,
];

/// A set of states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct States(pub u8);

impl States {
    pub const ANY: States = States(0x7f);
    pub fn one(s: State) -> States {
        States(1 << s as u8)
    }
    pub fn has(self, s: State) -> bool {
        self.0 & (1 << s as u8) != 0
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
}

use State::*;

/// Whether the standard allows `call` in state `s` (FMI 2.0, 4.2.4; "set" of an input or a
/// tunable parameter in StepComplete: which variables may be set is the FMU's to check).
pub fn allowed(call: Call, s: State) -> bool {
    let (i, im, sc, sf, t, e) =
        (s == Instantiated, s == InitializationMode, s == StepComplete, s == StepFailed, s == Terminated, s == Error);
    match call {
        Call::SetDebugLogging | Call::Reset => i | im | sc | sf | t | e,
        Call::SetupExperiment | Call::EnterInitializationMode => i,
        Call::ExitInitializationMode => im,
        Call::Terminate => sc | sf,
        Call::Get | Call::GetDirectionalDerivative => im | sc | sf | t | e,
        Call::Set | Call::SetRealInputDerivatives => i | im | sc,
        Call::GetFMUstate
        | Call::SetFMUstate
        | Call::FreeFMUstate
        | Call::SerializedFMUstateSize
        | Call::SerializeFMUstate
        | Call::DeSerializeFMUstate => i | im | sc | sf | t | e,
        Call::GetRealOutputDerivatives => sc | sf | t | e,
        Call::DoStep => sc,
        Call::CancelStep => false,
        Call::Status => sc | sf | t,
    }
}

/// The state after `call` answered `status` in state `s`, `None` if the standard does not
/// allow that answer there. `restored` is the set of states a successful fmi2SetFMUstate
/// restores. fmi2Pending (no asynchronous step) and fmi2Fatal (these FMUs never lose an
/// instance) are never allowed.
pub fn next(call: Call, s: State, status: i32, restored: States) -> Option<States> {
    const OK: i32 = 0;
    const WARNING: i32 = 1;
    const DISCARD: i32 = 2;
    const ERROR: i32 = 3;
    if !allowed(call, s) {
        // A call out of order is an error; Fatal stays Fatal.
        return (status == ERROR).then(|| States::one(if s == Fatal { Fatal } else { Error }));
    }
    match status {
        ERROR => Some(States::one(Error)),
        OK | WARNING => Some(match call {
            Call::EnterInitializationMode => States::one(InitializationMode),
            Call::ExitInitializationMode | Call::DoStep => States::one(StepComplete),
            Call::Terminate => States::one(Terminated),
            Call::Reset => States::one(Instantiated),
            Call::SetFMUstate => restored,
            _ => States::one(s),
        }),
        DISCARD => match call {
            Call::DoStep => Some(States::one(StepFailed)),
            Call::Status => Some(States::one(s)),
            _ => None,
        },
        _ => None,
    }
}

/// The states after `call` answered `status` from any of `from`; empty if no state of `from`
/// allows that answer.
pub fn after(call: Call, from: States, status: i32, restored: States) -> States {
    States(from.iter().filter_map(|s| next(call, s, status, restored)).fold(0, |a, b| a | b.0))
}
