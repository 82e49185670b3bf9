//! Times the closed-form derivations of the built-in arms:
//! `cargo run --release -p kinodyn --example symbolic_timing [NAME...]`.
#![allow(clippy::print_stdout, clippy::unwrap_used)]

use kinodyn::symbolic::{Expr, Symbols, dynamics, sym_chain};
use std::time::Instant;

fn main() -> kinodyn::Result<()> {
    let names: Vec<String> = std::env::args().skip(1).collect();
    let names = if names.is_empty() {
        ["scara", "planar2r", "stanford", "puma560", "ur5"]
            .map(String::from)
            .to_vec()
    } else {
        names
    };
    for name in &names {
        let m = kinodyn::library::load_robot(name)?;
        for symbolic in [false, true] {
            let mut s = if symbolic {
                Symbols::symbolic()
            } else {
                Symbols::numeric()
            };
            let t0 = Instant::now();
            let chain = sym_chain(&m, &mut s)?;
            let t1 = t0.elapsed();
            let d = dynamics(&m, &chain, &mut s)?;
            let t2 = t0.elapsed();
            let terms = |v: &[Vec<Expr>]| v.iter().flatten().map(Expr::len).sum::<usize>();
            println!(
                "{name:10} symbolic {symbolic:5}: fk {t1:>10.2?}, all {t2:>10.2?}; terms M {} C {} tau {}",
                terms(&d.mass_matrix),
                terms(&d.coriolis),
                d.tau.iter().map(Expr::len).sum::<usize>()
            );
        }
    }
    Ok(())
}
