//! Adding a variable is one declaration. `Extended` is the oscillator plus one tunable
//! parameter `gain`, declared in one line (marked below) next to the field it lives in; the
//! test finds it in modelDescription.xml, the documentation and the README table, in
//! fmi2GetReal / fmi2SetReal, and in the serialized FMU state.
use hydroarm_fmi_export::description::{documentation_html, markdown_table, model_description_xml, variables};
use hydroarm_fmi_export::instance::Instance;
use hydroarm_fmi_export::logging::Logger;
use hydroarm_fmi_export::{
    field, ByteReader, ByteWriter, Context, Declarations, FmuError, FmuModel, ModelInfo, StepOutcome,
};
use hydroarm_oscillator::Oscillator;

#[derive(Clone, Debug)]
struct Extended {
    osc: Oscillator,
    gain: f64,
}

impl FmuModel for Extended {
    fn info() -> ModelInfo {
        ModelInfo { model_identifier: "extended", model_name: "extended", ..Oscillator::info() }
    }
    fn declare(v: &mut Declarations<Self>) {
        v.include(|e| &e.osc, |e| &mut e.osc, Oscillator::declare);
        // The one place the new variable is declared:
        v.real("gain", "an added tunable parameter", field!(gain)).tunable().start(2.5).unit("1").min(0.0);
    }
    fn new() -> Self {
        Extended { osc: Oscillator::new(), gain: 0.0 }
    }
    fn update_outputs(&mut self, ctx: &Context, t: f64) -> Result<(), FmuError> {
        self.osc.update_outputs(ctx, t)
    }
    fn enter_initialization(&mut self, ctx: &Context, t: f64) -> Result<(), FmuError> {
        self.osc.enter_initialization(ctx, t)
    }
    fn exit_initialization(&mut self, ctx: &Context, t: f64) -> Result<(), FmuError> {
        self.osc.exit_initialization(ctx, t)
    }
    fn do_step(&mut self, ctx: &Context, t: f64, h: f64) -> Result<StepOutcome, FmuError> {
        self.osc.do_step(ctx, t, h)
    }
    fn serialize_state(&self, w: &mut ByteWriter) {
        self.osc.serialize_state(w)
    }
    fn deserialize_state(&mut self, r: &mut ByteReader) -> Result<(), FmuError> {
        self.osc.deserialize_state(r)
    }
}

fn instance<M: FmuModel>() -> Instance<M> {
    Instance::in_process(Logger::new(None, std::ptr::null_mut(), "test", false)).expect("valid declarations")
}

#[test]
fn one_declaration_reaches_every_part_of_the_fmu() {
    // Value reference: the next after the oscillator's 16.
    let vars = variables::<Extended>().unwrap();
    let gain = vars.iter().find(|v| v.name == "gain").expect("declared");
    assert_eq!((gain.vr, vars.len()), (17, variables::<Oscillator>().unwrap().len() + 1));
    // The descriptions.
    let xml = model_description_xml::<Extended>().unwrap();
    assert!(xml.contains(r#"<ScalarVariable name="gain" valueReference="17" description="an added tunable parameter" causality="parameter" variability="tunable" initial="exact">"#), "{xml}");
    assert!(xml.contains(r#"<Real unit="1" min="0.0" start="2.5"/>"#));
    assert!(documentation_html::<Extended>().unwrap().contains("<code>gain</code>"));
    assert!(markdown_table::<Extended>()
        .unwrap()
        .contains("| `gain` | 17 | Real | parameter | tunable | 1 | 2.5 | 0 ..  |"));
    // Get and set (the start written into the model, a set checked against min).
    let mut i = instance::<Extended>();
    i.enter_initialization().unwrap();
    i.exit_initialization().unwrap();
    let mut x = [0.0];
    i.get_real(&[17], &mut x).unwrap();
    assert_eq!(x[0], 2.5);
    i.set_real(&[17], &[3.25]).unwrap();
    assert!(i.set_real(&[17], &[-1.0]).is_err(), "below min");
    i.get_real(&[17], &mut x).unwrap();
    assert_eq!((x[0], i.model().gain), (3.25, 3.25));
    // The serialized state: 8 bytes more than the oscillator's, read back with the value.
    let bytes = i.serialize(&i.snapshot());
    let plain = instance::<Oscillator>();
    assert_eq!(bytes.len(), plain.serialize(&plain.snapshot()).len() + 8, "GUIDs of the same length");
    let s = i.deserialize(&bytes).unwrap();
    assert_eq!(s.model().gain, 3.25);
    let mut j = instance::<Extended>();
    j.restore(&s).unwrap();
    j.get_real(&[17], &mut x).unwrap();
    assert_eq!(x[0], 3.25);
}
