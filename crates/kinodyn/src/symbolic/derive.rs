//! What the closed forms derive from a chain: the geometric and task
//! Jacobians, the task coordinates, and the Euler–Lagrange dynamics
//! `tau = M(q) qdd + C(q, qd) qd + g(q)` (Spong, Hutchinson & Vidyasagar,
//! *Robot Modeling and Control*, ch. 7: eqs 7.47–7.56 for `M` from the link
//! Jacobians, 7.69–7.71 for `C` by Christoffel symbols).
//!
//! Linear velocity columns are exact derivatives of positions; angular
//! velocity columns are read off `dR/dq_j R^T = [w_j]x`, which the
//! canonical form reduces to the joint axis exactly.

use super::chain::{SymChain, Symbols, exact};
use super::expr::{Expr, Freq, Trig, Var};
use super::rational::Q;
use crate::error::{Error, Result};
use crate::model::{Model, TaskCoord};

/// A 3-vector of expressions.
pub type Vec3E = [Expr; 3];

/// `a . b`.
fn dot(a: &Vec3E, b: &Vec3E) -> Expr {
    (0..3).fold(Expr::zero(), |s, k| s.add(&a[k].mul(&b[k])))
}

/// `a x b`.
fn cross(a: &Vec3E, b: &Vec3E) -> Vec3E {
    [
        a[1].mul(&b[2]).sub(&a[2].mul(&b[1])),
        a[2].mul(&b[0]).sub(&a[0].mul(&b[2])),
        a[0].mul(&b[1]).sub(&a[1].mul(&b[0])),
    ]
}

/// `R v`, or `R^T v` when `transpose`.
fn rotate(r: &[[Expr; 3]; 3], v: &Vec3E, transpose: bool) -> Vec3E {
    std::array::from_fn(|i| {
        (0..3).fold(Expr::zero(), |s, k| {
            let rik = if transpose { &r[k][i] } else { &r[i][k] };
            s.add(&rik.mul(&v[k]))
        })
    })
}

/// The angular velocity per unit rate of joint `j` of a frame with rotation
/// `r`: in world axes `vee(dR/dq_j R^T)`, in the frame's own axes (`body`)
/// `vee(R^T dR/dq_j)`.
fn angular_column(r: &[[Expr; 3]; 3], j: usize, body: bool) -> Vec3E {
    let dr: [[Expr; 3]; 3] = std::array::from_fn(|a| std::array::from_fn(|b| r[a][b].diff_q(j)));
    // entry (a, b) of the skew matrix
    let s = |a: usize, b: usize| -> Expr {
        (0..3).fold(Expr::zero(), |acc, k| {
            let term = if body {
                r[k][a].mul(&dr[k][b])
            } else {
                dr[a][k].mul(&r[b][k])
            };
            acc.add(&term)
        })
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
        let w = angular_column(&t.r, j, false);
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
        (it.next().is_none() && t.mono.0.is_empty()).then_some((t.trig, *c))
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
                    .map(|j| dot(&axis, &angular_column(&t.r, j, false)))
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
        // the centre of mass in the world, and the link's velocities
        let p_com = add3(&frame.p, &rotate(&frame.r, &com, false));
        let jv: Vec<Vec3E> = (0..n)
            .map(|j| std::array::from_fn(|a| p_com[a].diff_q(j)))
            .collect();
        let jw: Vec<Vec3E> = (0..n).map(|j| angular_column(&frame.r, j, true)).collect();
        let iw: Vec<Vec3E> = jw
            .iter()
            .map(|w| {
                std::array::from_fn(|a| {
                    (0..3).fold(Expr::zero(), |s, b| s.add(&inertia[a][b].mul(&w[b])))
                })
            })
            .collect();
        for r in 0..n {
            for col in r..n {
                let e = dot(&jv[r], &jv[col]).mul(&mass).add(&dot(&jw[r], &iw[col]));
                m[r][col] = m[r][col].add(&e);
            }
        }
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
                    (0..n).fold(Expr::zero(), |s, i| {
                        let gamma = dm[i][k][j].add(&dm[j][k][i]).sub(&dm[k][i][j]).scale(half);
                        s.add(&gamma.mul(&Expr::var(Var::Qd(i as u8))))
                    })
                })
                .collect()
        })
        .collect();
    let tau = (0..n)
        .map(|k| {
            let mut t = gravity[k].add(&friction[k]);
            for j in 0..n {
                t = t
                    .add(&m[k][j].mul(&Expr::var(Var::Qdd(j as u8))))
                    .add(&coriolis[k][j].mul(&Expr::var(Var::Qd(j as u8))));
            }
            t
        })
        .collect::<Vec<Expr>>();
    let all = m
        .iter()
        .flatten()
        .chain(coriolis.iter().flatten())
        .chain(&tau);
    if all.clone().any(Expr::overflowed) {
        return Err(Error::Unsupported(
            "a coefficient of the closed-form dynamics passed 38 digits; derive with symbolic parameters".into(),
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
