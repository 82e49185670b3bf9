//! The URDF reader on arbitrary text (no base directory, no package paths):
//! Ok or Err, never a panic. An accepted model's degrees of freedom are its
//! joints' velocity sizes (mimic joints have none), and writing it back as
//! URDF does not panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let opts = kinodyn::io::UrdfOptions::default();
    if let Ok(import) = kinodyn::io::parse_urdf_str(text, None, &opts) {
        let model = &import.model;
        let nv: usize = model
            .joints()
            .iter()
            .filter(|j| j.mimic.is_none())
            .map(|j| j.kind.nv())
            .sum();
        assert_eq!(model.dof(), nv);
        let _ = kinodyn::io::model_to_urdf(model);
    }
});
