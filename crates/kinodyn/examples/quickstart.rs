//! Forward kinematics and the task Jacobian of the built-in SCARA at the
//! report's initial pose.
use kinodyn::prelude::*;

fn main() -> kinodyn::Result<()> {
    let model = kinodyn::library::scara();
    let mut data = Data::new(&model);
    let q = [0.8, 0.0, std::f64::consts::FRAC_PI_2, 0.1];
    let t = fk(&model, &mut data, &q);
    let h = t.to_homogeneous();
    for r in 0..4 {
        let row: Vec<String> = (0..4).map(|c| format!("{:>9.4}", h[(r, c)])).collect();
        #[allow(clippy::print_stdout)]
        {
            println!("{}", row.join(" "));
        }
    }
    let jt = task_jacobian(&model, &mut data, &q)?;
    #[allow(clippy::print_stdout)]
    {
        println!("task Jacobian (phi, x, y, z):\n{jt}");
    }
    Ok(())
}
