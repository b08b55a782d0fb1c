//! libFuzzer target: FMI call sequences decoded from the input bytes, made through the plant
//! FMU's exported C functions (linked in, Co-Simulation and Model Exchange), with the
//! invariants of `hydroarm_fuzz`. Before each
//! doStep the driver lowers `max_substeps` to 256, so that any step size costs at most 256
//! RKN4 sub-steps (a few ms under AddressSanitizer) or is refused at once.
#![no_main]
use hydroarm_fmi_host::static_functions;
use hydroarm_fuzz::{fuzz_one, me_functions, Target};
use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

fn target() -> &'static Target {
    static T: OnceLock<Target> = OnceLock::new();
    T.get_or_init(|| {
        let xml = hydroarm_plant::model_description().expect("modelDescription.xml");
        Target::new(static_functions!(hydroarm_plant::fmi2_abi), &xml, Some(("max_substeps", 256)))
            .with_model_exchange(me_functions!(hydroarm_plant::fmi2_me_abi))
    })
}

fuzz_target!(|data: &[u8]| fuzz_one(target(), data));
