//! Writes the seed corpus: one input per case of the C misuse matrix
//! (tests/fmi_driver/fmi_driver.c's CASES, same names), encoded as the call sequence the case
//! makes, plus a few long runs (steps, FMU states, a second instance) and Model Exchange
//! sessions. The same seeds serve every target: value references are picked by type and
//! causality of the FMU at hand (on an FMU without Model Exchange its instantiation fails and
//! the ME calls are skipped).
//!
//!   cargo run --release --bin make_seeds -- tests/fuzz/seeds
use hydroarm_fuzz::ops::{encode, Bytes, Len, MeArray, Op, Str, Time, Ty, Value, Vr};

fn inst(slot: u8) -> Op {
    Op::Instantiate { slot, name: Str::Text, fmu_type: 1, guid: Str::Text, callbacks: 0, logging: true }
}
fn inst_with(name: Str, fmu_type: i32, guid: Str, callbacks: u8) -> Op {
    Op::Instantiate { slot: 0, name, fmu_type, guid, callbacks, logging: true }
}
fn setup(start: f64, stop: Option<f64>) -> Op {
    Op::SetupExperiment { slot: 0, tolerance: None, start, stop }
}
fn enter() -> Op {
    Op::EnterInitializationMode { slot: 0 }
}
fn exit() -> Op {
    Op::ExitInitializationMode { slot: 0 }
}
/// Instantiated, set up at t = 0, initialised.
fn ready() -> Vec<Op> {
    vec![inst(0), setup(0.0, None), enter(), exit()]
}
fn step(h: f64) -> Op {
    Op::DoStep { slot: 0, time: Time::Current, h, no_prior: true }
}
fn step_at(dt: f64, h: f64) -> Op {
    Op::DoStep { slot: 0, time: Time::Offset(dt), h, no_prior: true }
}
fn get(ty: Ty, vrs: Vec<Vr>) -> Op {
    Op::Get { slot: 0, ty, vrs, null_vrs: false, null_values: false }
}
fn set(ty: Ty, vrs: Vec<Vr>, values: Vec<Value>) -> Op {
    Op::Set { slot: 0, ty, vrs, values, null_vrs: false, null_values: false }
}
fn set_real(vr: Vr, x: f64) -> Op {
    set(Ty::Real, vec![vr], vec![Value::Real(x)])
}
fn outputs() -> Op {
    get(Ty::Real, (0..8).map(Vr::Any).collect())
}
fn with(mut a: Vec<Op>, b: impl IntoIterator<Item = Op>) -> Vec<Op> {
    a.extend(b);
    a
}
fn get_state(state: u8) -> Op {
    Op::GetFMUstate { slot: 0, state, null: false }
}
fn deserialize(bytes: Bytes) -> Op {
    Op::DeSerialize { slot: 0, state: 1, bytes, null_bytes: false, null_state: false }
}
const UNKNOWN: Vr = Vr::Raw(4_000_000_000);

/// A Model Exchange instance in `slot`, set up at t = 0, initialised (Event Mode).
fn me_ready(slot: u8) -> Vec<Op> {
    vec![
        Op::Instantiate { slot, name: Str::Text, fmu_type: 0, guid: Str::Text, callbacks: 0, logging: true },
        Op::SetupExperiment { slot, tolerance: Some(1e-6), start: 0.0, stop: None },
        Op::EnterInitializationMode { slot },
        Op::ExitInitializationMode { slot },
        Op::NewDiscreteStates { slot, null: false },
        Op::EnterContinuousTimeMode { slot },
    ]
}
fn euler(slot: u8, h: f64) -> Op {
    Op::EulerStep { slot, h }
}
fn me_get(which: MeArray, len: Len) -> Op {
    Op::GetArray { slot: 0, which, len, null: false }
}
const ME_ARRAYS: [MeArray; 4] =
    [MeArray::Derivatives, MeArray::EventIndicators, MeArray::ContinuousStates, MeArray::Nominals];

fn cases() -> Vec<(&'static str, Vec<Op>)> {
    let r = ready;
    vec![
        ("inst_wrong_guid", vec![inst_with(Str::Empty, 1, Str::Empty, 0)]),
        ("inst_null_guid", vec![inst_with(Str::Text, 1, Str::Null, 0)]),
        ("inst_model_exchange", vec![inst_with(Str::Text, 0, Str::Text, 0)]),
        ("inst_invalid_fmutype", vec![inst_with(Str::Text, 2, Str::Text, 0)]),
        ("inst_empty_name", vec![inst_with(Str::Empty, 1, Str::Text, 0)]),
        ("inst_null_name", vec![inst_with(Str::Null, 1, Str::Text, 0)]),
        ("inst_null_callbacks", vec![inst_with(Str::Text, 1, Str::Text, 1)]),
        ("inst_null_logger", vec![inst_with(Str::Text, 1, Str::Text, 2)]),
        ("inst_two_same_name", vec![inst(0), inst(1), setup(0.0, None), Op::FreeInstance { slot: 1 }, enter(), exit()]),
        ("free_null", vec![Op::FreeInstance { slot: 0 }]),
        ("null_component", vec![step(1e-3), get(Ty::Real, vec![Vr::Any(0)]), Op::Terminate { slot: 1 }]),
        ("version_platform", vec![Op::VersionAndPlatform]),
        ("dostep_before_init", vec![inst(0), step(1e-3)]),
        ("dostep_in_init_mode", vec![inst(0), setup(0.0, None), enter(), step(1e-3)]),
        ("enter_init_twice", vec![inst(0), setup(0.0, None), enter(), enter()]),
        ("exit_init_without_enter", vec![inst(0), setup(0.0, None), exit()]),
        ("exit_init_twice", with(r(), [exit()])),
        ("setup_after_init", with(r(), [setup(0.0, None)])),
        ("getreal_in_instantiated", vec![inst(0), outputs()]),
        ("set_fixed_param_after_init", with(r(), [set_real(Vr::Any(60), 0.1)])),
        ("set_fixed_param_in_init", vec![inst(0), setup(0.0, None), enter(), set_real(Vr::Any(60), 0.1), exit()]),
        ("set_tunable_after_init", with(r(), [set_real(Vr::Tunable(0), 0.5), step(1e-3), outputs()])),
        ("set_output_after_init", with(r(), [set_real(Vr::Any(8), 1.0)])),
        ("getreal_after_terminate", with(r(), [step(1e-3), Op::Terminate { slot: 0 }, outputs()])),
        ("setreal_after_terminate", with(r(), [Op::Terminate { slot: 0 }, set_real(Vr::Input(0), 1.0)])),
        ("dostep_after_terminate", with(r(), [Op::Terminate { slot: 0 }, step(1e-3)])),
        ("double_terminate", with(r(), [Op::Terminate { slot: 0 }, Op::Terminate { slot: 0 }])),
        ("terminate_in_instantiated", vec![inst(0), Op::Terminate { slot: 0 }]),
        (
            "reset_then_reinit",
            with(r(), [step(1e-3), Op::Reset { slot: 0 }, setup(0.0, None), enter(), exit(), step(1e-3)]),
        ),
        ("reset_while_stepping", with(r(), [step(1e-3), step(1e-3), Op::Reset { slot: 0 }, outputs()])),
        ("reset_in_instantiated", vec![inst(0), Op::Reset { slot: 0 }, setup(0.0, None), enter(), exit()]),
        ("cancel_step_not_pending", with(r(), [Op::CancelStep { slot: 0 }])),
        (
            "error_state_then_reset",
            with(r(), [step(-1.0), outputs(), Op::Reset { slot: 0 }, setup(0.0, None), enter(), exit(), step(1e-3)]),
        ),
        ("last_successful_time", with(r(), [step(1e-3), Op::Status { slot: 0, which: 1, kind: 2, null_value: false }])),
        ("getreal_unknown_vr", with(r(), [get(Ty::Real, vec![UNKNOWN])])),
        ("setreal_unknown_vr", with(r(), [set_real(UNKNOWN, 1.0)])),
        ("getinteger_unknown_vr", with(r(), [get(Ty::Integer, vec![UNKNOWN])])),
        ("getreal_on_integer_vr", with(r(), [get(Ty::Real, vec![Vr::Raw(0x7fff_fff0)])])),
        ("getinteger_on_real_vr", with(r(), [get(Ty::Integer, vec![Vr::Raw(100)])])),
        ("getboolean_on_real_vr", with(r(), [get(Ty::Boolean, vec![Vr::Raw(100)])])),
        ("getstring_on_real_vr", with(r(), [get(Ty::String, vec![Vr::Raw(100)])])),
        ("setinteger_on_real_vr", with(r(), [set(Ty::Integer, vec![Vr::Raw(10)], vec![Value::Integer(1)])])),
        ("setreal_on_bool_vr", with(r(), [set(Ty::Boolean, vec![Vr::Raw(10)], vec![Value::Integer(1)])])),
        (
            "nvr0_null_arrays",
            with(r(), [Op::Get { slot: 0, ty: Ty::Real, vrs: vec![], null_vrs: true, null_values: true }]),
        ),
        (
            "null_vr_array",
            with(r(), [Op::Get { slot: 0, ty: Ty::Real, vrs: vec![Vr::Any(1)], null_vrs: true, null_values: false }]),
        ),
        (
            "null_value_array_get",
            with(r(), [Op::Get { slot: 0, ty: Ty::Real, vrs: vec![Vr::Any(1)], null_vrs: false, null_values: true }]),
        ),
        (
            "null_value_array_set",
            with(
                r(),
                [Op::Set {
                    slot: 0,
                    ty: Ty::Real,
                    vrs: vec![Vr::Input(0)],
                    values: vec![Value::Real(1.0)],
                    null_vrs: false,
                    null_values: true,
                }],
            ),
        ),
        ("setreal_nan", with(r(), [set_real(Vr::Input(0), f64::NAN), step(1e-3)])),
        ("setreal_inf", with(r(), [set_real(Vr::Input(0), f64::INFINITY), step(1e-3)])),
        ("setreal_neg_inf", with(r(), [set_real(Vr::Input(0), f64::NEG_INFINITY), step(1e-3)])),
        ("setstring_null", with(r(), [set(Ty::String, vec![Vr::Any(0)], vec![Value::Str(Str::Null)])])),
        (
            "set_get_roundtrip",
            with(r(), [set_real(Vr::Input(1), 0.25), get(Ty::Real, vec![Vr::Input(1)]), step(1e-3), outputs()]),
        ),
        ("dostep_negative_h", with(r(), [step(-1e-3)])),
        ("dostep_zero_h", with(r(), [step(0.0)])),
        ("dostep_nan_h", with(r(), [step(f64::NAN)])),
        ("dostep_wrong_point", with(r(), [step(1e-3), step_at(-1e-3, 1e-3)])),
        ("dostep_inexact_point", with(r(), [step(1e-3), step_at(1e-12, 1e-3)])),
        ("dostep_past_stop", vec![inst(0), setup(0.0, Some(5e-3)), enter(), exit(), step(2e-2)]),
        (
            "debug_logging_known",
            with(r(), [Op::SetDebugLogging { slot: 0, on: true, categories: vec![0, 1], null: false }]),
        ),
        (
            "debug_logging_unknown",
            with(r(), [Op::SetDebugLogging { slot: 0, on: true, categories: vec![200], null: false }]),
        ),
        (
            "debug_logging_null_categories",
            with(r(), [Op::SetDebugLogging { slot: 0, on: true, categories: vec![0], null: true }]),
        ),
        (
            "error_logged_logging_off",
            vec![
                Op::Instantiate {
                    slot: 0,
                    name: Str::Text,
                    fmu_type: 1,
                    guid: Str::Text,
                    callbacks: 0,
                    logging: false,
                },
                step(1e-3),
            ],
        ),
        (
            "fmustate_roundtrip",
            with(
                r(),
                [
                    step(1e-3),
                    get_state(0),
                    step(1e-3),
                    outputs(),
                    Op::SetFMUstate { slot: 0, state: Some(0) },
                    step(1e-3),
                    outputs(),
                    Op::FreeFMUstate { slot: 0, state: 0, null: false },
                ],
            ),
        ),
        (
            "fmustate_serialize_roundtrip",
            with(
                r(),
                [
                    step(1e-3),
                    get_state(0),
                    deserialize(Bytes::Mutated { state: 0, flips: vec![], keep: u16::MAX }),
                    inst(1),
                    Op::SetFMUstate { slot: 0, state: Some(1) },
                    step(1e-3),
                    outputs(),
                ],
            ),
        ),
        (
            "fmustate_corrupted",
            with(
                r(),
                [
                    step(1e-3),
                    get_state(0),
                    deserialize(Bytes::Mutated { state: 0, flips: vec![], keep: 30 }),
                    outputs(),
                ],
            ),
        ),
        (
            "fmustate_garbage",
            with(r(), [deserialize(Bytes::Raw((0..64u32).map(|k| (0xA5 ^ (k * 37)) as u8).collect())), outputs()]),
        ),
        (
            // A genuine state with its machine-state byte (offset 20 + the 38-byte GUID) made
            // Fatal (StepComplete 2 ^ 4 = 6), then set and freed: fuzz_controller's leak.
            "fmustate_fatal_state",
            with(
                r(),
                [
                    get_state(0),
                    deserialize(Bytes::Mutated { state: 0, flips: vec![(58, 4)], keep: u16::MAX }),
                    Op::SetFMUstate { slot: 0, state: Some(1) },
                    Op::FreeFMUstate { slot: 0, state: 1, null: false },
                ],
            ),
        ),
        (
            "serialize_small_buffer",
            with(
                r(),
                [
                    get_state(0),
                    Op::Serialize { slot: 0, state: Some(0), delta: -1, null_size: false, null_bytes: false },
                ],
            ),
        ),
        (
            "free_null_fmustate",
            with(
                r(),
                [
                    Op::FreeFMUstate { slot: 0, state: 3, null: false },
                    Op::FreeFMUstate { slot: 0, state: 0, null: true },
                ],
            ),
        ),
        ("set_null_fmustate", with(r(), [Op::SetFMUstate { slot: 0, state: None }])),
        (
            "log_format_safe",
            vec![inst_with(Str::Long, 1, Str::Text, 0), setup(0.0, None), enter(), set_real(UNKNOWN, 1.0)],
        ),
        // Beyond the matrix: the two holes of issue 20, long runs, a mutated state, two instances.
        ("huge_step", with(r(), [step(1e6), Op::Reset { slot: 0 }, setup(0.0, None), enter(), exit(), step(1e300)])),
        ("huge_torque", with(r(), [set_real(Vr::Input(1), 1e12), step(1e-3), outputs()])),
        (
            "steps_and_outputs",
            with(r(), (0..20).flat_map(|k| [set_real(Vr::Input(k as u8 % 7), 0.1 * k as f64), step(5e-3), outputs()])),
        ),
        (
            "mutated_state",
            with(
                r(),
                [
                    step(1e-3),
                    get_state(0),
                    deserialize(Bytes::Mutated { state: 0, flips: vec![(40, 0xff), (90, 0x01)], keep: u16::MAX }),
                    Op::SetFMUstate { slot: 0, state: Some(1) },
                    step(1e-3),
                    outputs(),
                ],
            ),
        ),
        (
            "two_instances",
            vec![
                inst(0),
                inst(1),
                setup(0.0, None),
                Op::SetupExperiment { slot: 1, tolerance: Some(1e-6), start: 0.0, stop: None },
                enter(),
                Op::EnterInitializationMode { slot: 1 },
                exit(),
                Op::ExitInitializationMode { slot: 1 },
                step(1e-3),
                Op::DoStep { slot: 1, time: Time::Current, h: 1e-3, no_prior: false },
                get_state(0),
                Op::SetFMUstate { slot: 1, state: Some(0) },
            ],
        ),
        (
            "statuses",
            with(
                r(),
                (0..5).flat_map(|w| (-1..4).map(move |k| Op::Status { slot: 0, which: w, kind: k, null_value: false })),
            ),
        ),
        (
            "derivatives",
            with(
                r(),
                [
                    Op::DirectionalDerivative {
                        slot: 0,
                        unknowns: vec![Vr::Any(8)],
                        knowns: vec![Vr::Input(0)],
                        seed: vec![1.0],
                    },
                    Op::SetRealInputDerivatives {
                        slot: 0,
                        vrs: vec![Vr::Input(0)],
                        orders: vec![1],
                        values: vec![1.0],
                    },
                    Op::GetRealOutputDerivatives { slot: 0, vrs: vec![Vr::Any(8)], orders: vec![1] },
                ],
            ),
        ),
        // Model Exchange: a session as a master runs it, misuse, FMU states, beside a CS instance.
        (
            "me_session",
            with(
                me_ready(0),
                ME_ARRAYS
                    .map(|w| me_get(w, Len::Exact))
                    .into_iter()
                    .chain((0..20).map(|_| euler(0, 1e-3)))
                    .chain([
                        set_real(Vr::Input(1), 5.0),
                        Op::EnterEventMode { slot: 0 },
                        Op::NewDiscreteStates { slot: 0, null: false },
                        Op::EnterContinuousTimeMode { slot: 0 },
                    ])
                    .chain((0..5).map(|_| euler(0, 1e-3)))
                    .chain([Op::Terminate { slot: 0 }, me_get(MeArray::Derivatives, Len::Exact), outputs()]),
            ),
        ),
        (
            "me_misuse",
            vec![
                me_ready(0)[0].clone(),
                me_get(MeArray::Derivatives, Len::Exact),
                Op::Reset { slot: 0 },
                me_get(MeArray::Nominals, Len::Exact),
                setup(0.0, None),
                enter(),
                me_get(MeArray::ContinuousStates, Len::Exact),
                exit(),
                Op::SetContinuousStates { slot: 0, len: Len::Exact, edits: vec![], null: false },
                Op::Reset { slot: 0 },
                setup(0.0, None),
                enter(),
                exit(),
                Op::EnterContinuousTimeMode { slot: 0 },
                me_get(MeArray::Derivatives, Len::Raw(13)),
                me_get(MeArray::ContinuousStates, Len::Raw(0)),
                Op::GetArray { slot: 0, which: MeArray::Derivatives, len: Len::Exact, null: true },
                Op::SetContinuousStates { slot: 0, len: Len::Exact, edits: vec![(0, f64::NAN)], null: false },
                Op::SetContinuousStates { slot: 0, len: Len::Raw(15), edits: vec![], null: false },
                Op::SetTime { slot: 0, time: Time::Offset(-1.0) },
                Op::SetTime { slot: 0, time: Time::Offset(f64::INFINITY) },
                Op::CompletedIntegratorStep { slot: 0, no_prior: false, null: true },
                step(1e-3),
                Op::Status { slot: 0, which: 0, kind: 0, null_value: false },
                Op::GetRealOutputDerivatives { slot: 0, vrs: vec![Vr::Any(8)], orders: vec![1] },
                set(Ty::Integer, vec![Vr::Tunable(0)], vec![Value::Integer(3)]),
            ],
        ),
        (
            "me_calls_on_cs",
            with(
                r(),
                [
                    Op::EnterEventMode { slot: 0 },
                    Op::SetTime { slot: 0, time: Time::Current },
                    me_get(MeArray::Derivatives, Len::Exact),
                    Op::EulerStep { slot: 0, h: 1e-3 },
                ],
            ),
        ),
        (
            "me_states",
            with(
                me_ready(0),
                [
                    euler(0, 1e-3),
                    get_state(0),
                    euler(0, 1e-3),
                    Op::SetFMUstate { slot: 0, state: Some(0) },
                    euler(0, 1e-3),
                    deserialize(Bytes::Mutated { state: 0, flips: vec![(60, 0x40)], keep: u16::MAX }),
                    Op::SetFMUstate { slot: 0, state: Some(1) },
                    euler(0, 1e-3),
                    Op::Serialize { slot: 0, state: Some(0), delta: 0, null_size: false, null_bytes: false },
                    Op::EnterEventMode { slot: 0 },
                    Op::SetFMUstate { slot: 0, state: Some(0) },
                    euler(0, 1e-3),
                ],
            ),
        ),
        (
            "me_beside_cs",
            with(
                with(me_ready(0), [inst(1), Op::SetupExperiment { slot: 1, tolerance: None, start: 0.0, stop: None }]),
                [
                    Op::EnterInitializationMode { slot: 1 },
                    Op::ExitInitializationMode { slot: 1 },
                    euler(0, 1e-3),
                    Op::DoStep { slot: 1, time: Time::Current, h: 1e-3, no_prior: false },
                    euler(0, 1e-3),
                    Op::GetFMUstate { slot: 1, state: 0, null: false },
                    Op::SetFMUstate { slot: 0, state: Some(0) },
                    euler(1, 1e-3),
                ],
            ),
        ),
    ]
}

fn main() {
    let dir = std::env::args().nth(1).unwrap_or_else(|| "tests/fuzz/seeds".into());
    std::fs::create_dir_all(&dir).expect("create the seed directory");
    let cases = cases();
    for (name, ops) in &cases {
        std::fs::write(format!("{dir}/{name}"), encode(ops)).expect("write a seed");
    }
    println!("{} seeds in {dir}", cases.len());
}
