//! Inverse kinematics of the built-in SCARA: the closed form (report eqs
//! 11-14) at the report's target and at a generic one, and the numeric
//! solver on the same task target.
use kinodyn::kinematics::ik::{IkMethod, IkOptions, IkTarget, solve};
use kinodyn::math::DVec;
use std::f64::consts::FRAC_PI_2;

#[allow(clippy::print_stdout)]
fn main() -> kinodyn::Result<()> {
    let model = kinodyn::library::scara();
    let targets = [[FRAC_PI_2, 0.4, -0.1577, 1.05], [0.3, 0.45, -0.2, 0.9]];
    for (task, method) in targets
        .iter()
        .flat_map(|t| [(t, IkMethod::Analytic), (t, IkMethod::Numeric)])
    {
        let target = IkTarget::Task(DVec::from_column_slice(task));
        let opts = IkOptions {
            restarts: 16,
            ..IkOptions::default()
        };
        println!("target (phi, x, y, z) = {task:?}, {method:?}:");
        for s in solve(&model, &target, method, &opts)? {
            println!(
                "  {:<8} q = ({:.6} m, {:.6} rad, {:.6} rad, {:.6} m)  residual {:.1e}  iterations {}",
                s.branch.as_deref().unwrap_or("numeric"),
                s.q[0],
                s.q[1],
                s.q[2],
                s.q[3],
                s.residual,
                s.iterations
            );
        }
    }
    Ok(())
}
