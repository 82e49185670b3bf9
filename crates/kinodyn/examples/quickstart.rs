//! Loads the SCARA from its URDF and computes the joint forces of one
//! state by RNEA.
use kinodyn::prelude::*;

fn main() -> kinodyn::Result<()> {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/scara.urdf");
    let model = load(urdf)?;
    let mut data = Data::new(&model);
    let (q, qd, qdd) = ([0.8, 0.0, 1.2, 0.1], [0.1; 4], [0.5; 4]);
    let tau = rnea(&model, &mut data, &q, &qd, &qdd);
    #[allow(clippy::print_stdout)]
    {
        println!("tau = {}", tau.transpose());
    }
    Ok(())
}
