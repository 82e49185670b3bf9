//! What the closed forms derive from a chain: the geometric and task
//! Jacobians, the task coordinates, and the Euler–Lagrange dynamics
//! `tau = M(q) qdd + C(q, qd) qd + g(q)` (Spong, Hutchinson & Vidyasagar,
//! *Robot Modeling and Control*, ch. 7: eqs 7.47–7.56 for `M` from the link
//! Jacobians, 7.69–7.71 for `C` by Christoffel symbols).
//!
//! The tool Jacobian's linear columns are exact derivatives of the tool's
//! position; its angular columns are read off `dR/dq_j R^T = [w_j]x`, which
//! the canonical form reduces to the joint axis exactly. `M` sums each
//! link's `m v_i . v_j + w_i^T I w_j` with the velocity columns in the
//! link's own frame, built from the frame just after each joint (its axis
//! `z`): they hold only the joints between, not the ones nearer the base
//! that `M` does not depend on, so the expansion stays small.

use super::chain::{SymChain, Symbols, exact};
use super::expr::{Expr, Freq, Sum, Trig, Var};
use super::rational::Q;
use crate::error::{Error, Result};
use crate::model::{Model, TaskCoord};

/// A 3-vector of expressions.
pub type Vec3E = [Expr; 3];

/// `a . b`.
fn dot(a: &Vec3E, b: &Vec3E) -> Expr {
    let mut s = Sum::new();
    for k in 0..3 {
        s.add_product(&a[k], &b[k]);
    }
    s.finish()
}

/// `a x b`.
fn cross(a: &Vec3E, b: &Vec3E) -> Vec3E {
    std::array::from_fn(|i| {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let mut s = Sum::new();
        s.add_product(&a[j], &b[k]);
        s.add_product_scaled(&a[k], &b[j], Q::int(-1));
        s.finish()
    })
}

/// `R v`, or `R^T v` when `transpose`.
fn rotate(r: &[[Expr; 3]; 3], v: &Vec3E, transpose: bool) -> Vec3E {
    std::array::from_fn(|i| {
        let mut s = Sum::new();
        for k in 0..3 {
            s.add_product(if transpose { &r[k][i] } else { &r[i][k] }, &v[k]);
        }
        s.finish()
    })
}

/// The angular velocity per unit rate of joint `j` of a frame with rotation
/// `r`, in world axes: `vee(dR/dq_j R^T)`.
fn angular_column(r: &[[Expr; 3]; 3], j: usize) -> Vec3E {
    let dr: [[Expr; 3]; 3] = std::array::from_fn(|a| std::array::from_fn(|b| r[a][b].diff_q(j)));
    // entry (a, b) of the skew matrix
    let s = |a: usize, b: usize| -> Expr {
        let mut s = Sum::new();
        for k in 0..3 {
            s.add_product(&dr[a][k], &r[b][k]);
        }
        s.finish()
    };
    [s(2, 1), s(0, 2), s(1, 0)]
}

/// The geometric Jacobian of the tool, `[v; w] = J qd` with `v` the
/// velocity of the tool point, base axes: rows `v_x, v_y, v_z, w_x, w_y,
/// w_z`, one column per joint.
pub fn geometric_jacobian(chain: &SymChain, n: usize) -> Vec<Vec<Expr>> {
    let t = &chain.t_world_tool;
    let mut rows: Vec<Vec<Expr>> = (0..6).map(|_| Vec::with_capacity(n)).collect();
    for j in 0..n {
        let w = angular_column(&t.r, j);
        for i in 0..3 {
            rows[i].push(t.p[i].diff_q(j));
        }
        for (i, w) in w.into_iter().enumerate() {
            rows[3 + i].push(w);
        }
    }
    rows
}

/// A task coordinate in closed form.
#[derive(Clone, Debug, PartialEq)]
pub enum TaskValue {
    /// A closed form (a position, or a planar angle that is a sum of joint
    /// angles, such as the SCARA's `phi = theta2 + theta3`).
    Exact(Expr),
    /// A planar angle `atan2(y, x)` that is no such sum.
    Atan2(Expr, Expr),
}

fn exact_vec(v: &crate::math::Vec3, what: &str) -> Result<Vec3E> {
    Ok([exact(v.x, what)?, exact(v.y, what)?, exact(v.z, what)?])
}

/// `atan2(y, x)` as a sum of joint angles when `y = sin(k . theta)` and
/// `x = cos(k . theta)` for joint angles only.
fn angle_sum(y: &Expr, x: &Expr, joints: usize) -> Option<Expr> {
    let single = |e: &Expr| -> Option<(Trig, Q)> {
        let mut it = e.terms();
        let (t, c) = it.next()?;
        (it.next().is_none() && t.mono.is_one()).then_some((t.trig, *c))
    };
    let (ty, cy) = single(y)?;
    let (tx, cx) = single(x)?;
    // sin(k . theta) and cos(k . theta): the angle is k . theta (and
    // -sin(k . theta) with cos: -k . theta)
    let (k, sign): (Freq, i128) = match (ty, tx) {
        (Trig::Sin(a), Trig::Cos(b)) if a == b && cx == Q::ONE && cy.abs() == Q::ONE => {
            (a, if cy == Q::ONE { 1 } else { -1 })
        }
        _ => return None,
    };
    if k[joints..].iter().any(|&c| c != 0) {
        return None;
    }
    let mut e = Expr::zero();
    for (j, &c) in k[..joints].iter().enumerate() {
        if c != 0 {
            e = e.add(&Expr::var(Var::Q(j as u8)).scale(Q::int(sign * c as i128)));
        }
    }
    Some(e)
}

/// The model's task coordinates and their Jacobian rows (`d coord / d q`)
/// in closed form. Errors for a model without a task space.
pub fn task_space(model: &Model, chain: &SymChain) -> Result<Vec<(String, TaskValue, Vec<Expr>)>> {
    let task = model.task_space().ok_or_else(|| {
        Error::Unsupported(format!("model `{}` declares no task space", model.name()))
    })?;
    let n = model.dof();
    let t = &chain.t_world_tool;
    let mut out = Vec::new();
    for e in &task.coords {
        match &e.coord {
            TaskCoord::Position(k) => {
                let row = (0..n).map(|j| t.p[*k].diff_q(j)).collect();
                out.push((e.name.clone(), TaskValue::Exact(t.p[*k].clone()), row));
            }
            TaskCoord::Angle {
                axis,
                reference,
                tool_axis,
            } => {
                let (axis, reference, tool_axis) = (
                    exact_vec(axis, "the task angle's axis")?,
                    exact_vec(reference, "the task angle's reference")?,
                    exact_vec(tool_axis, "the task angle's tool axis")?,
                );
                let a = rotate(&t.r, &tool_axis, false);
                let y = dot(&axis, &cross(&reference, &a));
                let x = dot(&reference, &a);
                let value = match angle_sum(&y, &x, n) {
                    Some(sum) => TaskValue::Exact(sum),
                    None => TaskValue::Atan2(y, x),
                };
                // its rate is axis . w
                let row = (0..n)
                    .map(|j| dot(&axis, &angular_column(&t.r, j)))
                    .collect();
                out.push((e.name.clone(), value, row));
            }
        }
    }
    Ok(out)
}

/// The Euler–Lagrange dynamics in closed form.
#[derive(Clone, Debug)]
pub struct SymDynamics {
    /// `M(q)`, n x n, symmetric.
    pub mass_matrix: Vec<Vec<Expr>>,
    /// `C(q, qd)` by Christoffel symbols, n x n (`C qd` the Coriolis and
    /// centrifugal forces; `Mdot - 2C` is skew).
    pub coriolis: Vec<Vec<Expr>>,
    /// `g(q) = dV/dq`.
    pub gravity: Vec<Expr>,
    /// Joint friction `Fv qd + Fc sign(qd)` per joint.
    pub friction: Vec<Expr>,
    /// `tau = M qdd + C qd + g + friction`, per joint.
    pub tau: Vec<Expr>,
}

/// The dynamics of `model`'s chain: each link's mass, centre of mass and
/// inertia from `symbols` (`m2`, `r2x`, `I2xx`, ... when symbolic), the
/// drives' armature (`Ja2`) on M's diagonal and their friction (`Fv2`,
/// `Fc2`). Gravity stays numeric.
pub fn dynamics(model: &Model, chain: &SymChain, symbols: &mut Symbols) -> Result<SymDynamics> {
    let n = model.dof();
    let g = exact_vec(&model.gravity(), "gravity")?;
    let mut m = vec![vec![Expr::zero(); n]; n];
    let mut potential = Expr::zero();
    for (i, frame) in chain.t_world_link.iter().enumerate() {
        let inertial = model.link_inertial(i);
        let k = i + 1;
        let mass = symbols.constant(&format!("m{k}"), inertial.mass)?;
        if mass.is_zero() {
            continue;
        }
        let c = inertial.com;
        let com = [
            symbols.length(&format!("r{k}x"), c.x)?,
            symbols.length(&format!("r{k}y"), c.y)?,
            symbols.length(&format!("r{k}z"), c.z)?,
        ];
        let ii = &inertial.inertia;
        let names = ["x", "y", "z"];
        let mut inertia: [[Expr; 3]; 3] =
            std::array::from_fn(|_| std::array::from_fn(|_| Expr::zero()));
        for a in 0..3 {
            for b in a..3 {
                let e = symbols.constant(&format!("I{k}{}{}", names[a], names[b]), ii[(a, b)])?;
                inertia[a][b] = e.clone();
                inertia[b][a] = e;
            }
        }
        // the link's velocity per unit rate of each joint j <= i, in its
        // own frame {i}, from `t` = T_(F_j, i): F_j is the frame just after
        // joint j's motion, where the joint's axis is z through the origin
        // (so each column involves only the joints between j and i, and
        // nothing nearer the base, which M does not depend on)
        let mut columns: Vec<(Vec3E, Vec3E)> = vec![Default::default(); i + 1];
        let mut t = chain.dh.steps[i].post.clone();
        for j in (0..=i).rev() {
            let step = &chain.dh.steps[j];
            let sign = Q::int(step.sign as i128);
            // the joint's axis z in {i}: the third row of t's rotation
            let axis: Vec3E = std::array::from_fn(|a| t.r[2][a].scale(sign));
            columns[j] = if step.revolute {
                // v = z x p_com with p_com in F_j, then in {i}: R^T v
                let p = add3(&t.p, &rotate(&t.r, &com, false));
                let v = [p[1].neg(), p[0].clone(), Expr::zero()];
                (rotate(&t.r, &v, true).map(|e| e.scale(sign)), axis)
            } else {
                (axis, Default::default())
            };
            if j > 0 {
                let before = &chain.dh.steps[j - 1];
                t = before.post.mul(&step.pre).mul(&step.joint).mul(&t);
            }
        }
        for r in 0..=i {
            let (v_r, w_r) = &columns[r];
            for (col, (v_c, w_c)) in columns.iter().enumerate().skip(r) {
                let mut e = Sum::new();
                e.add(&m[r][col]);
                e.add_product(&dot(v_r, v_c), &mass);
                e.add(&dot(w_r, &rotate(&inertia, w_c, false)));
                m[r][col] = e.finish();
            }
        }
        let p_com = add3(&frame.p, &rotate(&frame.r, &com, false));
        potential = potential.sub(&mass.mul(&dot(&g, &p_com)));
    }
    for r in 0..n {
        for col in 0..r {
            m[r][col] = m[col][r].clone();
        }
    }
    let mut friction = Vec::with_capacity(n);
    for (j, joint) in model.joints().iter().enumerate() {
        let k = j + 1;
        let armature = symbols.constant(&format!("Ja{k}"), joint.drive.armature())?;
        m[j][j] = m[j][j].add(&armature);
        let fv = symbols.constant(&format!("Fv{k}"), joint.drive.viscous)?;
        let fc = symbols.constant(&format!("Fc{k}"), joint.drive.coulomb)?;
        let qd = Expr::var(Var::Qd(j as u8));
        friction.push(fv.mul(&qd).add(&fc.mul(&Expr::var(Var::SignQd(j as u8)))));
    }
    let gravity: Vec<Expr> = (0..n).map(|j| potential.diff_q(j)).collect();
    // dM[k] = dM/dq_k
    let dm: Vec<Vec<Vec<Expr>>> = (0..n)
        .map(|k| {
            m.iter()
                .map(|row| row.iter().map(|e| e.diff_q(k)).collect())
                .collect()
        })
        .collect();
    let half = Q::new(1, 2);
    let coriolis: Vec<Vec<Expr>> = (0..n)
        .map(|k| {
            (0..n)
                .map(|j| {
                    let mut s = Sum::new();
                    for i in 0..n {
                        let qd = Expr::var(Var::Qd(i as u8));
                        s.add_product_scaled(&dm[i][k][j], &qd, half);
                        s.add_product_scaled(&dm[j][k][i], &qd, half);
                        s.add_product_scaled(&dm[k][i][j], &qd, -half);
                    }
                    s.finish()
                })
                .collect()
        })
        .collect();
    let tau = (0..n)
        .map(|k| {
            let mut t = Sum::new();
            t.add(&gravity[k]);
            t.add(&friction[k]);
            for j in 0..n {
                t.add_product(&m[k][j], &Expr::var(Var::Qdd(j as u8)));
                t.add_product(&coriolis[k][j], &Expr::var(Var::Qd(j as u8)));
            }
            t.finish()
        })
        .collect::<Vec<Expr>>();
    let all = m
        .iter()
        .flatten()
        .chain(coriolis.iter().flatten())
        .chain(&tau);
    if all.clone().any(Expr::overflowed) {
        return Err(Error::Unsupported(
            "a coefficient of the closed-form dynamics passed 38 digits, or a term held more than 12 variables; derive with symbolic parameters".into(),
        ));
    }
    Ok(SymDynamics {
        mass_matrix: m,
        coriolis,
        gravity,
        friction,
        tau,
    })
}

fn add3(a: &Vec3E, b: &Vec3E) -> Vec3E {
    std::array::from_fn(|i| a[i].add(&b[i]))
}
