//! Closed forms: the SCARA's FK prints as the report's eqs 5-8 with no
//! noise, and every closed form equals the numeric result on random D-H
//! robots at random states.

use crate::support::{random_dh_table, random_q, rng, scara};
use kinodyn::kinematics::fk;
use kinodyn::model::dh::{DhConvention, DhExtras};
use kinodyn::symbolic::{Expr, Names, Q, Term, Values, Var, sym_chain, text, text_scaled};
use kinodyn::{Data, Model, Se3};
use rand::Rng;

fn names(m: &Model, angles: &[f64]) -> Names {
    Names {
        joints: m.joints().iter().map(|j| j.name.clone()).collect(),
        params: Vec::new(),
        angles: angles.to_vec(),
    }
}

/// Lengths in mm: a length expression's constant terms (no prismatic
/// joint value in them) times 1000.
fn in_mm(m: &Model) -> impl Fn(&Term) -> Q + '_ {
    move |t: &Term| {
        let prismatic = t
            .mono
            .0
            .iter()
            .any(|(v, _)| matches!(v, Var::Q(j) if m.joints()[*j as usize].kind == kinodyn::JointKind::Prismatic));
        if prismatic { Q::ONE } else { Q::int(1000) }
    }
}

#[test]
fn scara_fk_is_the_reports_closed_form() {
    let m = scara();
    let chain = sym_chain(&m).unwrap();
    let n = names(&m, &chain.angles.values);
    let p = &chain.t_world_tool.p;
    let mm = in_mm(&m);
    let x = text_scaled(&p[0], &n, &mm);
    let y = text_scaled(&p[1], &n, &mm);
    let z = text_scaled(&p[2], &n, &mm);
    assert_eq!(x, "400 cos(theta2) + 250 cos(theta2 + theta3)");
    assert_eq!(y, "b4 - 257.7");
    assert_eq!(z, "b1 + 400 sin(theta2) + 250 sin(theta2 + theta3)");
    let r: Vec<Vec<String>> = chain
        .t_world_tool
        .r
        .iter()
        .map(|row| row.iter().map(|e| text(e, &n)).collect())
        .collect();
    assert_eq!(
        r,
        [
            ["cos(theta2 + theta3)", "sin(theta2 + theta3)", "0"],
            ["0", "0", "1"],
            ["sin(theta2 + theta3)", "-cos(theta2 + theta3)", "0"],
        ]
    );
}

/// A random D-H robot whose lengths are decimals of 0.1 mm and whose base
/// and tool turn by multiples of 15 degrees (closed forms need exact
/// constants). The twists and offsets are any angle up to 5 joints; beyond,
/// multiples of 15 degrees, as on real arms: every other constant angle
/// doubles the terms of the expanded closed form (a 7-joint chain with 14
/// of them has 1.3 million).
fn random_exact_robot(rng: &mut impl Rng, n: usize, convention: DhConvention) -> Model {
    let mut table = random_dh_table(rng, n, convention);
    let round = |x: f64| (x * 1e4).round() / 1e4;
    let step = 15f64.to_radians();
    for row in &mut table.rows {
        row.a = round(row.a);
        row.d = round(row.d);
        if n > 5 {
            row.alpha = (row.alpha / step).round() * step;
            row.theta = (row.theta / step).round() * step;
        }
    }
    let turn = |rng: &mut dyn rand::RngCore| {
        let axis = [
            kinodyn::math::Vec3::x_axis(),
            kinodyn::math::Vec3::y_axis(),
            kinodyn::math::Vec3::z_axis(),
        ][rng.random_range(0..3)];
        let angle = rng.random_range(-12..12) as f64 * 15f64.to_radians();
        let r = nalgebra::Rotation3::from_axis_angle(&axis, angle);
        let v = kinodyn::math::Vec3::new(
            round(rng.random_range(-0.5..0.5)),
            round(rng.random_range(-0.5..0.5)),
            round(rng.random_range(-0.5..0.5)),
        );
        Se3::new(*r.matrix(), v)
    };
    let base = turn(rng);
    let tool = turn(rng);
    let extras = DhExtras {
        name: format!("random{n}"),
        t_world_base: base,
        t_flange_tool: tool,
        ..DhExtras::default()
    };
    table.to_model(extras).unwrap()
}

#[test]
fn closed_form_fk_equals_numeric_fk_on_random_robots() {
    let mut rng = rng(808);
    for n in 2..=7 {
        for convention in [DhConvention::Standard, DhConvention::Modified] {
            let m = random_exact_robot(&mut rng, n, convention);
            let chain = sym_chain(&m).unwrap();
            assert_fk_matches(
                &m,
                &chain,
                &mut rng,
                100,
                1e-10,
                &format!("n {n} {convention:?}"),
            );
            // the rotation is orthonormal exactly: R R^T = I term by term
            // (short chains: the products of long ones hold 10^4 terms)
            if n > 3 {
                continue;
            }
            let r = &chain.t_world_tool.r;
            for i in 0..3 {
                for j in 0..3 {
                    let dot = (0..3).fold(Expr::zero(), |s, k| s.add(&r[i][k].mul(&r[j][k])));
                    assert_eq!(
                        dot,
                        Expr::int((i == j) as i128),
                        "n {n} {convention:?} (R R^T)[{i}][{j}]"
                    );
                }
            }
        }
    }
}

/// The closed form's tool pose equals `fk`'s to `tol` at `states` random
/// states of `m`.
fn assert_fk_matches(
    m: &Model,
    chain: &kinodyn::symbolic::SymChain,
    rng: &mut impl Rng,
    states: usize,
    tol: f64,
    what: &str,
) {
    let mut data = Data::new(m);
    for _ in 0..states {
        let q = random_q(rng, m);
        let t = fk(m, &mut data, &q);
        let at = Values {
            q: &q,
            angles: &chain.angles.values,
            ..Values::default()
        };
        let tt = &chain.t_world_tool;
        for i in 0..3 {
            let p = tt.p[i].eval(&at);
            assert!(
                (p - t.translation[i]).abs() < tol,
                "{what} p{i}: {p} vs {}",
                t.translation[i]
            );
            for j in 0..3 {
                let r = tt.r[i][j].eval(&at);
                assert!((r - t.rotation[(i, j)]).abs() < tol, "{what} r{i}{j}");
            }
        }
    }
}

/// Every built-in arm's closed-form FK equals its numeric FK.
#[test]
fn closed_form_fk_of_the_built_in_arms() {
    let mut rng = rng(809);
    for name in ["scara", "puma560", "stanford", "ur5", "panda", "planar2r"] {
        let m = kinodyn::model::library::builtin(name).unwrap();
        let chain = sym_chain(&m).unwrap();
        assert_fk_matches(&m, &chain, &mut rng, 50, 1e-12, name);
    }
}
