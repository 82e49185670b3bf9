//! The URDF reader on arbitrary text (no base directory, no package paths):
//! Ok or Err, never a panic. An accepted model has one joint per degree of
//! freedom and can be written back as URDF.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let opts = kinodyn::io::UrdfOptions::default();
    if let Ok(import) = kinodyn::io::parse_urdf_str(text, None, &opts) {
        let model = &import.model;
        assert_eq!(model.dof(), model.joints().len());
        let _ = kinodyn::io::model_to_urdf(model);
    }
});
