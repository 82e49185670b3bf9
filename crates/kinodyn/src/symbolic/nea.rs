//! One robot's dynamics and FK as straight-line code: the recursive
//! Newton–Euler algorithm (Luh, Walker & Paul 1980; Craig, *Introduction to
//! Robotics*, sec. 6.5) traced through a [`Graph`] with the chain's exact
//! constants, so every zero and one of the D-H table folds away and shared
//! products are computed once: the customised Newton–Euler model of Khalil
//! & Kleinfinger (1987). The same trace at rest gives `g(q)`, and per unit
//! acceleration without gravity the columns of `M(q)` (Walker & Orin 1982,
//! method 1); [`forward_kinematics`] multiplies the transforms out.
//!
//! Each D-H row is walked as `pre * joint * post` (`DhStep`): through the
//! constant parts the velocities and accelerations change frame only;
//! through `joint` (`Rz(theta) Tz(d)`, its axis `z` through the origin) the
//! joint's rate and acceleration enter. Forces go back the same way, and the
//! joint's torque is the moment (revolute) or force (prismatic) along `z`
//! in the frame just after the joint.

use super::chain::{DhStep, SymSteps, SymTransform, Symbols};
use super::graph::{Graph, Id, Input, V3};
use crate::error::{Error, Result};
use crate::model::Model;

/// Velocity `w`, angular acceleration `dw` and linear acceleration `a` of a
/// frame's origin (gravity included as an upward acceleration of the base),
/// in the frame's own axes.
#[derive(Clone, Copy)]
struct Motion {
    w: V3,
    dw: V3,
    a: V3,
}

/// A transform's rotation and translation as nodes.
struct Frame {
    r: [V3; 3],
    p: V3,
}

impl Frame {
    /// `self * o`.
    fn mul(&self, g: &mut Graph, o: &Frame) -> Frame {
        let mut r = self.r;
        for (i, row) in r.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                let col = [o.r[0][j], o.r[1][j], o.r[2][j]];
                *x = g.dot(&self.r[i], &col);
            }
        }
        let rp = g.rotate(&self.r, &o.p, false);
        Frame {
            r,
            p: g.add3(&self.p, &rp),
        }
    }
}

/// The tool pose `[x, y, z, R00, R01, ..., R22]` as nodes of `g`: the
/// chain's transforms multiplied out through the graph, so the constant
/// parts fold and each product is formed once.
pub fn forward_kinematics(chain: &SymSteps, g: &mut Graph) -> Vec<Id> {
    let (joints, angles) = (chain.angles.joints, chain.angles.values.clone());
    let mut t = frame(g, &chain.t_world_base, joints, &angles);
    for step in &chain.steps {
        for part in [&step.pre, &step.joint, &step.post] {
            let f = frame(g, part, joints, &angles);
            t = t.mul(g, &f);
        }
    }
    let tool = frame(g, &chain.t_flange_tool, joints, &angles);
    t = t.mul(g, &tool);
    let mut out = t.p.to_vec();
    out.extend(t.r.iter().flatten());
    out
}

fn frame(g: &mut Graph, t: &SymTransform, joints: usize, angles: &[f64]) -> Frame {
    let mut r = [[g.constant(0.0); 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = g.from_expr(&t.r[i][j], joints, angles);
        }
    }
    let p = std::array::from_fn(|i| g.from_expr(&t.p[i], joints, angles));
    Frame { r, p }
}

/// The motion of a child frame at `f` (child axes `f.r`, origin `f.p` in
/// the parent) that turns with the parent at `m` plus `w_rel`, `dw_rel`
/// (parent axes; `w_rel` along an axis through the child's origin).
fn carry(g: &mut Graph, m: &Motion, f: &Frame, w_rel: Option<(V3, V3)>) -> Motion {
    // the parent's point at the child's origin
    let wxp = g.cross(&m.w, &f.p);
    let t1 = g.cross(&m.dw, &f.p);
    let t2 = g.cross(&m.w, &wxp);
    let a = g.add3(&m.a, &t1);
    let a = g.add3(&a, &t2);
    let (w, dw) = match w_rel {
        Some((wr, dwr)) => {
            // w + w_rel, dw + w x w_rel + dw_rel
            let w = g.add3(&m.w, &wr);
            let c = g.cross(&m.w, &wr);
            let dw = g.add3(&m.dw, &c);
            (w, g.add3(&dw, &dwr))
        }
        None => (m.w, m.dw),
    };
    Motion {
        w: g.rotate(&f.r, &w, true),
        dw: g.rotate(&f.r, &dw, true),
        a: g.rotate(&f.r, &a, true),
    }
}

/// A wrench `(f, n)` at a child frame's origin in its axes, as the same
/// wrench at the parent's origin in the parent's axes.
fn wrench_to_parent(g: &mut Graph, f: &Frame, w: &(V3, V3)) -> (V3, V3) {
    let force = g.rotate(&f.r, &w.0, false);
    let moment = g.rotate(&f.r, &w.1, false);
    let pxf = g.cross(&f.p, &force);
    (force, g.add3(&moment, &pxf))
}

/// `tau` per joint of `model` (with the drives' armature and friction) as
/// nodes of `g`, inputs `q`, `qd`, `qdd` (and `p` for parameters from
/// `symbols`, named as [`dynamics`](super::dynamics) names them).
pub fn newton_euler(
    model: &Model,
    chain: &SymSteps,
    symbols: &mut Symbols,
    g: &mut Graph,
) -> Result<Vec<Id>> {
    let n = model.dof();
    let of = |g: &mut Graph, f: fn(u8) -> Input| (0..n).map(|j| g.input(f(j as u8))).collect();
    let state = State {
        rates: of(g, Input::Qd),
        accelerations: of(g, Input::Qdd),
        signs: of(g, Input::SignQd),
        gravity: true,
    };
    traced(model, chain, symbols, g, &state)
}

/// `g(q)`: [`newton_euler`] at rest.
pub fn gravity_torques(
    model: &Model,
    chain: &SymSteps,
    symbols: &mut Symbols,
    g: &mut Graph,
) -> Result<Vec<Id>> {
    let zeros = vec![g.constant(0.0); model.dof()];
    let state = State {
        rates: zeros.clone(),
        accelerations: zeros.clone(),
        signs: zeros,
        gravity: true,
    };
    traced(model, chain, symbols, g, &state)
}

/// `M(q)` (with the drives' armature), column `j` as [`newton_euler`] at
/// rest without gravity and with `qdd = e_j` (Walker & Orin's method 1),
/// row-major; the entries below the diagonal are those above it.
pub fn mass_matrix(
    model: &Model,
    chain: &SymSteps,
    symbols: &mut Symbols,
    g: &mut Graph,
) -> Result<Vec<Id>> {
    let n = model.dof();
    let (zero, one) = (g.constant(0.0), g.constant(1.0));
    let mut m = vec![zero; n * n];
    for c in 0..n {
        let mut accelerations = vec![zero; n];
        accelerations[c] = one;
        let state = State {
            rates: vec![zero; n],
            accelerations,
            signs: vec![zero; n],
            gravity: false,
        };
        let column = traced(model, chain, symbols, g, &state)?;
        for r in 0..=c {
            m[r * n + c] = column[r];
            m[c * n + r] = column[r];
        }
    }
    Ok(m)
}

/// The joint state a trace runs at: rates, accelerations and the signs of
/// the rates (Coulomb friction) as nodes, and whether gravity acts.
struct State {
    rates: Vec<Id>,
    accelerations: Vec<Id>,
    signs: Vec<Id>,
    gravity: bool,
}

/// The joint forces at `state`.
fn traced(
    model: &Model,
    chain: &SymSteps,
    symbols: &mut Symbols,
    g: &mut Graph,
    state: &State,
) -> Result<Vec<Id>> {
    let n = model.dof();
    let joints = chain.angles.joints;
    let angles = chain.angles.values.clone();
    let zero = g.constant(0.0);
    let ez = |x: Id| -> V3 { [zero, zero, x] };
    // gravity as an upward acceleration of the base, base axes
    let grav = if state.gravity {
        model.gravity()
    } else {
        crate::math::Vec3::zeros()
    };
    let mut up = [zero; 3];
    for (i, x) in [grav.x, grav.y, grav.z].into_iter().enumerate() {
        let e = super::chain::exact(-x, "gravity")?;
        up[i] = g.from_expr(&e, joints, &angles);
    }
    let base = frame(g, &chain.t_world_base, joints, &angles);
    let mut m = Motion {
        w: [zero; 3],
        dw: [zero; 3],
        a: g.rotate(&base.r, &up, true),
    };
    // outward: each link frame's motion, and the frames walked
    let mut link: Vec<Motion> = Vec::with_capacity(n);
    let mut walked: Vec<[Frame; 3]> = Vec::with_capacity(n);
    for (j, step) in chain.steps.iter().enumerate() {
        let DhStep {
            pre,
            joint,
            post,
            revolute,
            sign,
        } = step;
        let pre = frame(g, pre, joints, &angles);
        let jf = frame(g, joint, joints, &angles);
        let post = frame(g, post, joints, &angles);
        let s = g.constant(*sign as f64);
        let (qd, qdd) = (state.rates[j], state.accelerations[j]);
        let (rate, acc) = (g.mul(s, qd), g.mul(s, qdd));
        m = carry(g, &m, &pre, None);
        m = if *revolute {
            carry(g, &m, &jf, Some((ez(rate), ez(acc))))
        } else {
            // sliding along z: the frame's origin moves at `rate` z
            let mut moved = carry(g, &m, &jf, None);
            // in the child's axes z is the same axis: + 2 w x (rate z) + acc z
            let v = ez(rate);
            let c = g.cross(&moved.w, &v);
            let two = g.constant(2.0);
            let c2 = [g.mul(two, c[0]), g.mul(two, c[1]), g.mul(two, c[2])];
            moved.a = g.add3(&moved.a, &c2);
            moved.a = g.add3(&moved.a, &ez(acc));
            moved
        };
        m = carry(g, &m, &post, None);
        link.push(m);
        walked.push([pre, jf, post]);
    }
    // inward: each link's wrench, carried to the frame after its joint
    let mut child: Option<(V3, V3)> = None;
    let mut tau = vec![zero; n];
    for j in (0..n).rev() {
        let k = j + 1;
        let inertial = model.link_inertial(j);
        let mass = symbols.constant(&format!("m{k}"), inertial.mass)?;
        let mass = g.from_expr(&mass, joints, &angles);
        let c = inertial.com;
        let mut com = [zero; 3];
        for (a, (name, x)) in ["x", "y", "z"].iter().zip([c.x, c.y, c.z]).enumerate() {
            let e = symbols.length(&format!("r{k}{name}"), x)?;
            com[a] = g.from_expr(&e, joints, &angles);
        }
        let names = ["x", "y", "z"];
        let mut inertia = [[zero; 3]; 3];
        for a in 0..3 {
            for b in a..3 {
                let e = symbols.constant(
                    &format!("I{k}{}{}", names[a], names[b]),
                    inertial.inertia[(a, b)],
                )?;
                inertia[a][b] = g.from_expr(&e, joints, &angles);
                inertia[b][a] = inertia[a][b];
            }
        }
        let lm = link[j];
        // the centre of mass's acceleration, the link's force and moment
        let t1 = g.cross(&lm.dw, &com);
        let wxc = g.cross(&lm.w, &com);
        let t2 = g.cross(&lm.w, &wxc);
        let ac = g.add3(&lm.a, &t1);
        let ac = g.add3(&ac, &t2);
        let force: V3 = std::array::from_fn(|i| g.mul(mass, ac[i]));
        let iw = g.rotate(&inertia, &lm.w, false);
        let idw = g.rotate(&inertia, &lm.dw, false);
        let gyro = g.cross(&lm.w, &iw);
        let cxf = g.cross(&com, &force);
        let moment = g.add3(&idw, &gyro);
        let moment = g.add3(&moment, &cxf);
        let mut w = (force, moment);
        if let Some(cw) = child.take() {
            w = (g.add3(&w.0, &cw.0), g.add3(&w.1, &cw.1));
        }
        let [pre, jf, post] = &walked[j];
        let after_joint = wrench_to_parent(g, post, &w);
        let drive = &model.joints()[j].drive;
        let along = if chain.steps[j].revolute {
            after_joint.1[2]
        } else {
            after_joint.0[2]
        };
        let s = g.constant(chain.steps[j].sign as f64);
        let mut t = g.mul(s, along);
        let k = j + 1;
        for (name, value, x) in [
            (format!("Ja{k}"), drive.armature(), state.accelerations[j]),
            (format!("Fv{k}"), drive.viscous, state.rates[j]),
            (format!("Fc{k}"), drive.coulomb, state.signs[j]),
        ] {
            let e = symbols.constant(&name, value)?;
            let c = g.from_expr(&e, joints, &angles);
            let term = g.mul(c, x);
            t = g.add(t, term);
        }
        tau[j] = t;
        let before_joint = wrench_to_parent(g, jf, &after_joint);
        child = Some(wrench_to_parent(g, pre, &before_joint));
    }
    if tau
        .iter()
        .any(|&t| g.as_const(t).is_some_and(|x| !x.is_finite()))
    {
        return Err(Error::Unsupported(
            "the Newton–Euler code has a constant that is not finite".into(),
        ));
    }
    Ok(tau)
}
