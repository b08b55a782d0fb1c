//! libFuzzer target: FMI call sequences decoded from the input bytes, made through the controller
//! FMU's exported C functions (linked in), with the invariants of `hydroarm_fuzz`.
#![no_main]
use hydroarm_fmi_host::static_functions;
use hydroarm_fuzz::{fuzz_one, Target};
use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

fn target() -> &'static Target {
    static T: OnceLock<Target> = OnceLock::new();
    T.get_or_init(|| {
        let xml = hydroarm_controller::model_description().expect("modelDescription.xml");
        Target::new(static_functions!(hydroarm_controller::fmi2_abi), &xml, None)
    })
}

fuzz_target!(|data: &[u8]| fuzz_one(target(), data));
