//! The TOML model reader on arbitrary text: Ok or Err, never a panic. An
//! accepted model is sane: its degrees of freedom are its joints' velocity
//! sizes (mimic joints have none), and the TOML the
//! writer makes of it is read back to a model with the same joints.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(model) = kinodyn::io::parse_model_str(text, "fuzz.toml") {
        let nv: usize = model
            .joints()
            .iter()
            .filter(|j| j.mimic.is_none())
            .map(|j| j.kind.nv())
            .sum();
        assert_eq!(model.dof(), nv);
        let written = kinodyn::io::model_to_toml(&model);
        let back = kinodyn::io::parse_model_str(&written, "fuzz.toml");
        assert!(
            back.is_ok(),
            "the written model is refused: {back:?}\n{written}"
        );
        if let Ok(back) = back {
            assert_eq!(back.dof(), model.dof());
        }
    }
});
