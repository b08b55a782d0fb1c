//! fmi2Instantiate, fmi2Reset and fmi2DeSerializeFMUstate start from a clone of one model built
//! once per process: it must be, byte for byte of its FMU state, a model built afresh.
use hydroarm_fmi_export::instance::Instance;

#[test]
fn the_cloned_model_is_a_fresh_one() {
    Instance::<hydroarm_oscillator::Oscillator>::check_prototype().unwrap();
}
