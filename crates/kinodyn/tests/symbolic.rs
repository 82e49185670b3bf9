//! Closed forms: the SCARA's FK prints as the report's eqs 5-8 with no
//! noise, and every closed form equals the numeric result on random D-H
//! robots at random states.

use crate::support::{random_dh_table, random_q, rng, scara};
use kinodyn::kinematics::fk;
use kinodyn::model::dh::{DhConvention, DhExtras};
use kinodyn::symbolic::{
    Expr, Names, Q, Symbols, Term, Values, Var, length_unit_scale, sym_chain, text, text_scaled,
};
use kinodyn::{Data, Model, Se3};
use rand::Rng;

fn names(m: &Model, angles: &[f64]) -> Names {
    Names {
        joints: m.joints().iter().map(|j| j.name.clone()).collect(),
        params: Vec::new(),
        angles: angles.to_vec(),
        latex: false,
    }
}

/// Lengths of dimension `dim` shown in mm: the SCARA's prismatic joint
/// values are lengths.
fn in_mm(m: &Model, dim: i32) -> impl Fn(&Term) -> Q + '_ {
    length_unit_scale(
        dim,
        Q::int(1000),
        move |v| matches!(v, Var::Q(j) if m.joints()[j as usize].kind == kinodyn::JointKind::Prismatic),
    )
}

#[test]
fn scara_fk_is_the_reports_closed_form() {
    let m = scara();
    let chain = sym_chain(&m, &mut Symbols::numeric()).unwrap();
    let n = names(&m, &chain.dh.angles.values);
    let p = &chain.t_world_tool.p;
    let mm = in_mm(&m, 1);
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
/// and tool turn by multiples of `step` degrees (15 when `None`; closed
/// forms need exact constants). The twists and offsets are any angle when
/// `step` is `None`, else multiples of it, as on real arms: every other
/// constant angle doubles the terms of the expanded closed form (a 7-joint
/// chain with 14 of them has 1.3 million terms in its position), and
/// `sqrt(2)`, `sqrt(3)` from multiples of 15 degrees double them again.
/// `revolute`: every joint revolute (else about 30% are prismatic).
fn random_exact_robot(
    rng: &mut impl Rng,
    n: usize,
    convention: DhConvention,
    step: Option<f64>,
    revolute: bool,
) -> Model {
    let mut table = random_dh_table(rng, n, convention);
    let round = |x: f64| (x * 1e4).round() / 1e4;
    for row in &mut table.rows {
        if revolute {
            row.kind = kinodyn::JointKind::Revolute;
        }
        if rng.random_bool(0.5) {
            row.drive = kinodyn::Drive {
                rotor_inertia: round(rng.random_range(0.0..0.01)),
                gear_ratio: 1.0,
                viscous: round(rng.random_range(0.0..2.0)),
                coulomb: round(rng.random_range(0.0..1.0)),
            };
        }
        row.a = round(row.a);
        row.d = round(row.d);
        if let Some(deg) = step {
            let step = deg.to_radians();
            row.alpha = (row.alpha / step).round() * step;
            row.theta = (row.theta / step).round() * step;
        }
    }
    let turns = 360.0 / step.unwrap_or(15.0);
    let turn = |rng: &mut dyn rand::RngCore| {
        let axis = [
            kinodyn::math::Vec3::x_axis(),
            kinodyn::math::Vec3::y_axis(),
            kinodyn::math::Vec3::z_axis(),
        ][rng.random_range(0..3)];
        let k = rng.random_range(0..turns as i32) as f64;
        let angle = k * (360.0 / turns).to_radians();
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
            let m = random_exact_robot(&mut rng, n, convention, (n > 5).then_some(15.0), false);
            let chain = sym_chain(&m, &mut Symbols::numeric()).unwrap();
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
            angles: &chain.dh.angles.values,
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
        let m = kinodyn::library::builtin(name).unwrap();
        let chain = sym_chain(&m, &mut Symbols::numeric()).unwrap();
        assert_fk_matches(&m, &chain, &mut rng, 50, 1e-12, name);
    }
}

/// The closed-form dynamics (M, C by Christoffel, g, tau) and Jacobian of
/// the built-in arms, their constants substituted exactly, equal the
/// numeric ones at random states.
#[test]
fn closed_form_dynamics_of_the_built_in_arms() {
    let mut rng = rng(810);
    for name in ["scara", "puma560", "stanford", "ur5", "planar2r"] {
        let m = kinodyn::library::builtin(name).unwrap();
        assert_dynamics_match(name, &m, Symbols::numeric(), &mut rng);
    }
}

/// The same for random D-H robots of 2 to 6 joints, both conventions, every
/// constant a named parameter: any twist up to 3 joints, multiples of 15
/// deg at 4, of 90 deg from 5 (as on real arms: arbitrary constant angles
/// double the expanded terms each).
#[test]
fn closed_form_dynamics_of_random_robots() {
    let mut rng = rng(811);
    for n in 2..=6 {
        for convention in [DhConvention::Standard, DhConvention::Modified] {
            let step = match n {
                2 | 3 => None,
                4 => Some(15.0),
                _ => Some(90.0),
            };
            let m = random_exact_robot(&mut rng, n, convention, step, false);
            let what = format!("random {n} {convention:?}");
            assert_dynamics_match(&what, &m, Symbols::symbolic(), &mut rng);
        }
    }
}

/// The same for random 7-joint arms, all revolute (the largest closed
/// forms: about 270 k terms in C), both conventions, every constant a
/// parameter.
#[test]
fn closed_form_dynamics_of_random_seven_joint_arms() {
    let mut rng = rng(812);
    for convention in [DhConvention::Standard, DhConvention::Modified] {
        let m = random_exact_robot(&mut rng, 7, convention, Some(90.0), true);
        let what = format!("random 7R {convention:?}");
        assert_dynamics_match(&what, &m, Symbols::symbolic(), &mut rng);
    }
}

/// M, C, g, tau (with the drives' armature and friction) and the tool
/// Jacobian in closed form equal Euler–Lagrange, RNEA and the numeric
/// Jacobian at 100 random states, to 1e-10 relative.
fn assert_dynamics_match(what: &str, m: &Model, mut symbols: Symbols, rng: &mut impl Rng) {
    use kinodyn::ReferenceFrame;
    use kinodyn::dynamics::lagrange::{coriolis_matrix, gravity_vector, mass_matrix};
    use kinodyn::dynamics::rnea;
    use kinodyn::kinematics::tool_jacobian;
    use kinodyn::symbolic::{dynamics, geometric_jacobian};
    let n = m.dof();
    let chain = sym_chain(m, &mut symbols).unwrap();
    let dy = dynamics(m, &chain, &mut symbols).unwrap();
    let jac = geometric_jacobian(&chain, n);
    let mut data = Data::new(m);
    for _ in 0..100 {
        let q = random_q(rng, m);
        let qd: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let qdd: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
        let at = Values {
            q: &q,
            qd: &qd,
            qdd: &qdd,
            params: &symbols.values,
            angles: &chain.dh.angles.values,
        };
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-10 * b.abs().max(1.0);
        let mm = mass_matrix(m, &mut data, &q).clone();
        let cc = coriolis_matrix(m, &mut data, &q, &qd).clone();
        let gg = gravity_vector(m, &mut data, &q).clone();
        let tau = rnea(m, &mut data, &q, &qd, &qdd).clone();
        let jj = tool_jacobian(m, &mut data, &q, ReferenceFrame::World).clone();
        for r in 0..n {
            for c in 0..n {
                let v = dy.mass_matrix[r][c].eval(&at);
                assert!(
                    close(v, mm[(r, c)]),
                    "{what}: M[{r}][{c}] {v} vs {}",
                    mm[(r, c)]
                );
                let v = dy.coriolis[r][c].eval(&at);
                assert!(
                    close(v, cc[(r, c)]),
                    "{what}: C[{r}][{c}] {v} vs {}",
                    cc[(r, c)]
                );
            }
            let v = dy.gravity[r].eval(&at);
            assert!(close(v, gg[r]), "{what}: g[{r}] {v} vs {}", gg[r]);
            let v = dy.tau[r].eval(&at);
            assert!(close(v, tau[r]), "{what}: tau[{r}] {v} vs {}", tau[r]);
        }
        for r in 0..6 {
            for c in 0..n {
                let v = jac[r][c].eval(&at);
                assert!(
                    close(v, jj[(r, c)]),
                    "{what}: J[{r}][{c}] {v} vs {}",
                    jj[(r, c)]
                );
            }
        }
    }
}

/// The SCARA's task coordinates, task Jacobian (the report's eq 16, as
/// corrected in SCARA.md) and gravity forces in closed form.
#[test]
fn scara_task_space_and_dynamics_in_closed_form() {
    use kinodyn::symbolic::{TaskValue, dynamics, task_space};
    let m = scara();
    let mut symbols = Symbols::numeric();
    let chain = sym_chain(&m, &mut symbols).unwrap();
    let n = names(&m, &chain.dh.angles.values);
    let mm = in_mm(&m, 1);
    let ratio = in_mm(&m, 0);
    let task = task_space(&m, &chain).unwrap();
    let shown: Vec<(String, String, Vec<String>)> = task
        .iter()
        .map(|(name, value, row)| {
            let value = match value {
                TaskValue::Exact(e) if name == "phi" => text(e, &n),
                TaskValue::Exact(e) => text_scaled(e, &n, &mm),
                TaskValue::Atan2(..) => "atan2".into(),
            };
            // d x / d b1 is a ratio, d x / d theta2 a length per radian
            let row = row
                .iter()
                .zip(m.joints())
                .map(|(e, joint)| match (name == "phi", joint.kind) {
                    (true, _) => text(e, &n),
                    (false, kinodyn::JointKind::Prismatic) => text_scaled(e, &n, &ratio),
                    (false, _) => text_scaled(e, &n, &mm),
                })
                .collect();
            (name.clone(), value, row)
        })
        .collect();
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    assert_eq!(
        shown,
        [
            (
                "phi".to_string(),
                "theta2 + theta3".to_string(),
                s(&["0", "1", "1", "0"])
            ),
            (
                "x".to_string(),
                "400 cos(theta2) + 250 cos(theta2 + theta3)".to_string(),
                s(&[
                    "0",
                    "-400 sin(theta2) - 250 sin(theta2 + theta3)",
                    "-250 sin(theta2 + theta3)",
                    "0"
                ])
            ),
            (
                "y".to_string(),
                "b4 - 257.7".to_string(),
                s(&["0", "0", "0", "1"])
            ),
            (
                "z".to_string(),
                "b1 + 400 sin(theta2) + 250 sin(theta2 + theta3)".to_string(),
                s(&[
                    "1",
                    "400 cos(theta2) + 250 cos(theta2 + theta3)",
                    "250 cos(theta2 + theta3)",
                    "0"
                ])
            ),
        ]
    );
    let d = dynamics(&m, &chain, &mut symbols).unwrap();
    let g: Vec<String> = d.gravity.iter().map(|e| text(e, &n)).collect();
    // y1 points down: the rail and the revolute joints carry no weight, the quill does
    assert_eq!(g, ["0", "0", "0", "-1.4715"]); // m4 g = 0.15 kg * 9.81 m/s^2, exactly
    for e in d.mass_matrix.iter().flatten().chain(&d.tau) {
        assert!(!e.overflowed());
    }
}

/// The Newton–Euler recursion and the transform products traced into a
/// graph (the bodies of the generated inverse dynamics, M, g and FK) equal
/// RNEA, Euler–Lagrange's M and g, and `fk` on random D-H robots of 1 to 7
/// joints, both conventions, any twist, prismatic and flipped joints,
/// drives with armature and friction, constants numeric and symbolic.
#[test]
fn traced_code_equals_the_numeric_algorithms_on_random_robots() {
    use kinodyn::dynamics::rnea;
    use kinodyn::symbolic::graph::{Graph, Input};
    use kinodyn::symbolic::nea::{forward_kinematics, gravity_torques, newton_euler};
    let mut rng = rng(813);
    for n in 1..=7 {
        for convention in [DhConvention::Standard, DhConvention::Modified] {
            for symbolic in [false, true] {
                let m = random_exact_robot(&mut rng, n, convention, None, false);
                let mut symbols = if symbolic {
                    Symbols::symbolic()
                } else {
                    Symbols::numeric()
                };
                let chain = kinodyn::symbolic::sym_steps(&m, &mut symbols).unwrap();
                let mut g = Graph::new();
                let tau = newton_euler(&m, &chain, &mut symbols, &mut g).unwrap();
                let pose = forward_kinematics(&chain, &mut g);
                let mass =
                    kinodyn::symbolic::nea::mass_matrix(&m, &chain, &mut symbols, &mut g).unwrap();
                let grav = gravity_torques(&m, &chain, &mut symbols, &mut g).unwrap();
                let mut data = Data::new(&m);
                for _ in 0..100 {
                    let q = random_q(&mut rng, &m);
                    let qd: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
                    let qdd: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
                    let input = |i| match i {
                        Input::Q(j) => q[j as usize],
                        Input::Qd(j) => qd[j as usize],
                        Input::Qdd(j) => qdd[j as usize],
                        Input::Param(k) => symbols.values[k as usize],
                        Input::SinQ(j) => q[j as usize].sin(),
                        Input::CosQ(j) => q[j as usize].cos(),
                        Input::SignQd(j) => {
                            qd[j as usize].signum() * (qd[j as usize] != 0.0) as u8 as f64
                        }
                    };
                    let got = g.eval(&tau, input);
                    let mm = kinodyn::dynamics::lagrange::mass_matrix(&m, &mut data, &q).clone();
                    for (k, v) in g.eval(&mass, input).iter().enumerate() {
                        let want = mm[(k / n, k % n)];
                        assert!(
                            (v - want).abs() <= 1e-10 * want.abs().max(1.0),
                            "n {n}: M[{k}] {v} vs {want}"
                        );
                    }
                    let gg = kinodyn::dynamics::lagrange::gravity_vector(&m, &mut data, &q).clone();
                    for (k, v) in g.eval(&grav, input).iter().enumerate() {
                        assert!(
                            (v - gg[k]).abs() <= 1e-10 * gg[k].abs().max(1.0),
                            "n {n}: g[{k}] {v} vs {}",
                            gg[k]
                        );
                    }
                    let t = *fk(&m, &mut data, &q);
                    let want_pose: Vec<f64> = t
                        .translation
                        .iter()
                        .copied()
                        .chain((0..3).flat_map(|i| (0..3).map(move |j| t.rotation[(i, j)])))
                        .collect();
                    for (k, (a, b)) in g.eval(&pose, input).iter().zip(&want_pose).enumerate() {
                        assert!(
                            (a - b).abs() <= 1e-10,
                            "n {n} {convention:?}: pose[{k}] {a} vs {b}"
                        );
                    }
                    let want = rnea(&m, &mut data, &q, &qd, &qdd).clone();
                    for j in 0..n {
                        assert!(
                            (got[j] - want[j]).abs() <= 1e-10 * want[j].abs().max(1.0),
                            "n {n} {convention:?} symbolic {symbolic}: tau{j} {} vs {}",
                            got[j],
                            want[j]
                        );
                    }
                }
            }
        }
    }
}

/// The exact identities of the closed-form dynamics, term by term (no
/// tolerance): M is symmetric, and `dM/dt - 2 C` is skew-symmetric for C
/// by Christoffel symbols (Spong et al., property 7.2), on the built-in
/// arms and random robots of 2 to 5 joints with symbolic parameters.
#[test]
fn closed_form_dynamics_hold_their_identities_exactly() {
    use kinodyn::symbolic::{Sum, dynamics};
    let mut rng = rng(814);
    let mut cases: Vec<(String, Model, Symbols)> = ["scara", "puma560", "stanford", "ur5"]
        .iter()
        .map(|n| {
            (
                n.to_string(),
                kinodyn::library::builtin(n).unwrap(),
                Symbols::numeric(),
            )
        })
        .collect();
    for n in 2..=5 {
        for convention in [DhConvention::Standard, DhConvention::Modified] {
            let m = random_exact_robot(&mut rng, n, convention, Some(90.0), false);
            cases.push((format!("random {n} {convention:?}"), m, Symbols::symbolic()));
        }
    }
    for (what, m, mut symbols) in cases {
        let n = m.dof();
        let chain = sym_chain(&m, &mut symbols).unwrap();
        let d = dynamics(&m, &chain, &mut symbols).unwrap();
        // dM/dt = sum_k dM/dq_k qd_k
        let mdot = |r: usize, c: usize| {
            let mut s = Sum::new();
            for k in 0..n {
                s.add_product(&d.mass_matrix[r][c].diff_q(k), &Expr::var(Var::Qd(k as u8)));
            }
            s.finish()
        };
        let two = Q::int(2);
        for r in 0..n {
            for c in 0..n {
                assert_eq!(
                    d.mass_matrix[r][c], d.mass_matrix[c][r],
                    "{what}: M[{r}][{c}]"
                );
                let nrc = mdot(r, c).sub(&d.coriolis[r][c].scale(two));
                let ncr = mdot(c, r).sub(&d.coriolis[c][r].scale(two));
                assert!(
                    nrc.add(&ncr).is_zero(),
                    "{what}: N[{r}][{c}] + N[{c}][{r}] != 0"
                );
            }
        }
    }
}
