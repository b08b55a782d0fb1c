//! The derivative calls on a model that declares all three capabilities ([`Ramp`]) and on
//! one that declares none ([`Sum`]): what each mode allows, the refusals and their messages.
use super::super::test_model::{Sum, Y};
use super::super::*;
use crate::declare::Declarations;
use crate::derivatives::{Capabilities, DerivativeMode};
use crate::field;
use crate::model::{Context, FmuError, ModelInfo, StepOutcome};
use crate::testing::Log;

/// `x' = u` (x an output, the state), `y = k u`; `u` a continuous input, `k` tunable, `x0` the
/// fixed initial state. Value references: u 1, x 2, y 3, k 4, x0 5.
#[derive(Clone, Debug, Default)]
struct Ramp {
    u: f64,
    du: f64,
    x: f64,
    x0: f64,
    k: f64,
}
const U: u32 = 1;
const X: u32 = 2;
const RY: u32 = 3;
const RK: u32 = 4;
const X0: u32 = 5;

impl Ramp {
    /// d unknown / d known at the current state (module docs); 0 where nothing depends.
    fn partial(&self, mode: DerivativeMode, unknown: u32, known: u32) -> f64 {
        let init = mode == DerivativeMode::Initialization;
        match (unknown, known) {
            (RY, U) => self.k,
            (RY, RK) if init => self.u,
            (X, X0) if init => 1.0,
            _ => 0.0,
        }
    }
}

impl FmuModel for Ramp {
    fn info() -> ModelInfo {
        ModelInfo {
            model_identifier: "ramp",
            model_name: "ramp",
            capabilities: Capabilities {
                provides_directional_derivative: true,
                can_interpolate_inputs: true,
                max_output_derivative_order: 1,
            },
            ..ModelInfo::default()
        }
    }
    fn declare(v: &mut Declarations<Self>) {
        v.time();
        v.real("u", "input", field!(u)).vr(U).input();
        v.real("x", "integral of u", field!(x)).vr(X).output().depends_on(&[]).initial_depends_on(&["x0"]);
        v.real("y", "k u", |at| at.computed(|m: &mut Self, _| Ok(m.k * m.u))).vr(RY).output().depends_on(&["u"]);
        v.real("k", "gain", field!(k)).vr(RK).tunable().start(2.0);
        v.real("x0", "initial x", field!(x0)).vr(X0).parameter();
    }
    fn new() -> Self {
        Ramp::default()
    }
    fn exit_initialization(&mut self, _: &Context, _: f64) -> Result<(), FmuError> {
        self.x = self.x0;
        Ok(())
    }
    /// The exact integral of the ramp `u + du (t - t_step)`.
    fn do_step(&mut self, _: &Context, _: f64, h: f64) -> Result<StepOutcome, FmuError> {
        self.x += self.u * h + 0.5 * self.du * h * h;
        Ok(StepOutcome::Ok)
    }
    fn directional_derivative(
        &mut self,
        _: &Context,
        mode: DerivativeMode,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), FmuError> {
        for (o, &z) in out.iter_mut().zip(unknowns) {
            *o = knowns.iter().zip(seed).map(|(&k, &s)| self.partial(mode, z, k) * s).sum();
        }
        Ok(())
    }
    fn output_derivatives(&mut self, _: &Context, vrs: &[u32], _: &[i32], out: &mut [f64]) -> Result<(), FmuError> {
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = if vr == X { self.u } else { self.k * self.du };
        }
        Ok(())
    }
    fn set_input_derivatives(&mut self, _: &[u32], values: &[f64]) -> Result<(), FmuError> {
        self.du = values[0];
        Ok(())
    }
}

fn instance<M: FmuModel>(log: &Log) -> Instance<M> {
    let logger = Logger::new(crate::testing::logger(), log as *const Log as *mut std::ffi::c_void, "t", false);
    let t = Table::<M>::new().unwrap();
    let m = t.new_model().unwrap();
    Instance::new(logger, String::new(), t.into(), m, crate::state::Interface::CoSimulation)
}

fn last(log: &Log) -> String {
    log.lock().unwrap().last().map(|m| m.2.clone()).unwrap_or_default()
}

#[test]
fn flags_reach_the_model_description() {
    let xml = crate::description::model_description_xml::<Ramp>().unwrap();
    for attr in
        ["providesDirectionalDerivative=\"true\"", "canInterpolateInputs=\"true\"", "maxOutputDerivativeOrder=\"1\""]
    {
        assert!(xml.contains(attr), "{attr} missing");
    }
    let xml = crate::description::model_description_xml::<Sum>().unwrap();
    for attr in
        ["providesDirectionalDerivative=\"false\"", "canInterpolateInputs=\"false\"", "maxOutputDerivativeOrder=\"0\""]
    {
        assert!(xml.contains(attr), "{attr} missing");
    }
}

/// A model without the capabilities: every call refused, naming the flag.
#[test]
fn undeclared_capabilities_are_refused() {
    let log = Log::default();
    let mut i = instance::<Sum>(&log);
    i.enter_initialization().unwrap();
    i.exit_initialization().unwrap();
    assert!(i.get_directional_derivative(&[Y], &[1], &[1.0], &mut [0.0]).is_err());
    assert!(last(&log).contains("providesDirectionalDerivative = false"), "{}", last(&log));
    assert!(i.get_real_output_derivatives(&[Y], &[1], &mut [0.0]).is_err());
    assert!(last(&log).contains("maxOutputDerivativeOrder = 0"));
    assert!(i.set_real_input_derivatives(&[1], &[1], &[1.0]).is_err());
    assert!(last(&log).contains("canInterpolateInputs = false"));
}

/// Step Mode: outputs by inputs only; Initialization Mode: initial unknowns by inputs and
/// initial = exact variables. Every refusal names its reason.
#[test]
fn directional_derivative_modes() {
    let log = Log::default();
    let mut i = instance::<Ramp>(&log);
    i.set_real(&[U, X0], &[0.75, 3.0]).unwrap();
    i.enter_initialization().unwrap();
    let mut out = [f64::NAN; 2];
    // Initialization Mode: dy/dk = u, dx/dx0 = 1, dy/du = k.
    i.get_directional_derivative(&[RY, X], &[RK, X0], &[2.0, -1.0], &mut out).unwrap();
    assert_eq!(out, [0.75 * 2.0, -1.0]);
    i.get_directional_derivative(&[RY], &[U], &[0.5], &mut out[..1]).unwrap();
    assert_eq!(out[0], 1.0);
    // An input is not an initial unknown.
    assert!(i.get_directional_derivative(&[U], &[U], &[1.0], &mut out[..1]).is_err());
    assert!(last(&log).contains("is not an unknown in Initialization mode"), "{}", last(&log));
    i.exit_initialization().unwrap();
    // Step Mode: only inputs are knowns.
    i.get_directional_derivative(&[RY, X], &[U], &[0.5], &mut out).unwrap();
    assert_eq!(out, [1.0, 0.0]);
    for known in [RK, X0] {
        assert!(i.get_directional_derivative(&[RY], &[known], &[1.0], &mut out[..1]).is_err());
        assert!(last(&log).contains("is not a known in Step mode"), "{}", last(&log));
    }
    assert!(i.get_directional_derivative(&[RK], &[U], &[1.0], &mut out[..1]).is_err());
    assert!(last(&log).contains("is not an unknown in Step mode"));
    assert!(i.get_directional_derivative(&[99], &[U], &[1.0], &mut out[..1]).is_err());
    assert!(last(&log).contains("unknown unknown value reference 99"), "{}", last(&log));
    // The independent variable is no known (not an input).
    assert!(i.get_directional_derivative(&[RY], &[0], &[1.0], &mut out[..1]).is_err());
    assert!(last(&log).contains("not a known"), "{}", last(&log));
    assert!(i.get_directional_derivative(&[RY], &[U], &[f64::NAN], &mut out[..1]).is_err());
    assert!(last(&log).contains("dvKnown[0] = NaN is not finite"), "{}", last(&log));
    // Nothing asked: nothing computed, fine.
    i.get_directional_derivative(&[], &[], &[], &mut []).unwrap();
}

#[test]
fn output_derivatives_are_checked() {
    let log = Log::default();
    let mut i = instance::<Ramp>(&log);
    i.set_real(&[U], &[0.25]).unwrap();
    i.enter_initialization().unwrap();
    i.exit_initialization().unwrap();
    let mut out = [f64::NAN; 2];
    i.get_real_output_derivatives(&[X, RY], &[1, 1], &mut out).unwrap();
    assert_eq!(out, [0.25, 0.0]);
    for order in [0, 2, -1] {
        assert!(i.get_real_output_derivatives(&[X], &[order], &mut out[..1]).is_err());
        assert!(last(&log).contains(&format!("order {order} outside 1..=1")), "{}", last(&log));
    }
    assert!(i.get_real_output_derivatives(&[U], &[1], &mut out[..1]).is_err());
    assert!(last(&log).contains("not output"));
    assert!(i.get_real_output_derivatives(&[77], &[1], &mut out[..1]).is_err());
}

/// Input derivatives: only order 1 of continuous inputs, finite; a refused call changes nothing;
/// an accepted one is used by the next step (the ramp's exact integral).
#[test]
fn input_derivatives_are_checked_and_used() {
    let log = Log::default();
    let mut i = instance::<Ramp>(&log);
    i.set_real(&[U], &[1.0]).unwrap();
    i.enter_initialization().unwrap();
    i.exit_initialization().unwrap();
    for (vrs, orders, vals, msg) in [
        (&[U], &[2], &[1.0], "order 2 not supported"),
        (&[X], &[1], &[1.0], "is not a continuous input"),
        (&[RK], &[1], &[1.0], "is not a continuous input"),
        (&[U], &[1], &[f64::INFINITY], "is not finite"),
        (&[55], &[1], &[1.0], "unknown input value reference 55"),
    ] {
        assert!(i.set_real_input_derivatives(vrs, orders, vals).is_err());
        assert!(last(&log).contains(msg), "{msg}: {}", last(&log));
    }
    assert_eq!(i.model().du, 0.0);
    i.set_real_input_derivatives(&[U], &[1], &[4.0]).unwrap();
    i.do_step(0.0, 0.5).unwrap();
    assert_eq!(i.model().x, 0.5 + 0.5 * 4.0 * 0.25);
    let mut out = [f64::NAN];
    i.get_real_output_derivatives(&[RY], &[1], &mut out).unwrap();
    assert_eq!(out[0], 2.0 * 4.0);
}
