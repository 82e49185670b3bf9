//! Runs one kernel many times, for instruction counts under callgrind and
//! quick timings:
//!
//! ```sh
//! cargo build --release -p kinodyn --example kernel_profile
//! valgrind --tool=callgrind target/release/examples/kernel_profile ur5 rnea 10000
//! target/release/examples/kernel_profile ur5 rnea 1000000   # prints ns per call
//! ```
//!
//! Kernels: fk, jacobian, rnea, crba, aba, cholesky, lagrange, none (the
//! loop alone, for subtracting). The state is the benches' seeded one.
//! ROBOT is a built-in name or a URDF file; for a URDF, the environment
//! variables `TIP` (the chain's tip link) and `TOOL` (a link or frame name)
//! select the chain and the tool, as `kinodyn bench --tip-link --tool` do,
//! and `PACKAGE=NAME=DIR` resolves `package://NAME/` mesh paths.
#![allow(clippy::print_stdout, clippy::print_stderr)]

use kinodyn::dynamics::{aba, crba, forward_dynamics_cholesky, lagrange, rnea};
use kinodyn::kinematics::{fk, tool_jacobian};
use kinodyn::{Data, ReferenceFrame};
use std::hint::black_box;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 4 {
        eprintln!("usage: kernel_profile ROBOT KERNEL ITERATIONS");
        std::process::exit(2);
    }
    let Some(model) = kinodyn::library::builtin(&args[1]).or_else(|| urdf(&args[1])) else {
        eprintln!("unknown robot {}", args[1]);
        std::process::exit(2);
    };
    let iters: usize = args[3].parse().unwrap_or(1000);
    let n = model.dof();
    let state = |k: f64| -> Vec<f64> {
        (0..n)
            .map(|i| 0.1 + 0.37 * k * ((i as f64 + 1.0) * 0.7).sin())
            .collect()
    };
    let (q, qd, qdd, tau) = (state(1.0), state(2.0), state(3.0), state(-1.5));
    let mut d = Data::new(&model);
    let mut acc = 0.0;
    let t0 = std::time::Instant::now();
    for _ in 0..iters {
        let q = black_box(&q[..]);
        acc += match args[2].as_str() {
            "fk" => fk(&model, &mut d, q).translation.x,
            "jacobian" => tool_jacobian(&model, &mut d, q, ReferenceFrame::World)[(0, 0)],
            "rnea" => rnea(&model, &mut d, q, &qd, &qdd)[0],
            "crba" => crba(&model, &mut d, q)[(0, 0)],
            "aba" => aba(&model, &mut d, q, &qd, &tau)[0],
            "cholesky" => forward_dynamics_cholesky(&model, &mut d, q, &qd, &tau)[0],
            "lagrange" => lagrange::inverse_dynamics(&model, &mut d, q, &qd, &qdd)[0],
            "none" => q[0],
            k => {
                eprintln!("unknown kernel {k}");
                std::process::exit(2);
            }
        };
    }
    let dt = t0.elapsed();
    println!(
        "{} {} {:.1} ns/call ({acc:e})",
        args[1],
        args[2],
        dt.as_nanos() as f64 / iters as f64
    );
}

/// The URDF file `path` with the chain up to `$TIP` and the tool `$TOOL`.
fn urdf(path: &str) -> Option<kinodyn::Model> {
    let opts = kinodyn::io::urdf::UrdfOptions {
        tip_link: std::env::var("TIP").ok(),
        package_paths: std::env::var("PACKAGE")
            .ok()
            .and_then(|p| {
                let (name, dir) = p.split_once('=')?;
                Some(vec![(name.to_string(), dir.into())])
            })
            .unwrap_or_default(),
        ..Default::default()
    };
    let model = match kinodyn::io::urdf::read_urdf(std::path::Path::new(path), &opts) {
        Ok(import) => import.model,
        Err(e) => {
            eprintln!("{path}: {e}");
            return None;
        }
    };
    match std::env::var("TOOL") {
        Ok(tool) => model.with_tool_frame(&tool).ok(),
        Err(_) => Some(model),
    }
}
