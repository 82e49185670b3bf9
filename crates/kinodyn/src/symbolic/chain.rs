//! Forward kinematics of a D-H chain in closed form: the product of the
//! elementary transforms of each row (standard `Rz(theta) Tz(d) Tx(a)
//! Rx(alpha)`, modified `Rx(alpha) Tx(a) Rz(theta) Tz(d)`; Spong et al.,
//! *Robot Modeling and Control*, sec. 3.2; Craig, *Introduction to
//! Robotics*, sec. 3.4) between the model's base and tool transforms, with
//! every constant exact.
//!
//! Constants come from the model's `f64` values: a length or mass as the
//! decimal it was written as ([`Q::from_decimal_f64`]: `257.7 mm` is
//! `2577/10000 m`), an angle that is a multiple of 15 degrees as its exact
//! sine and cosine (`cos 90 deg = 0`, `sin 45 deg = sqrt(2)/2`).

use super::expr::{Expr, Freq, MAX_ANGLES, Sum, Var};
use super::rational::Q;
use crate::error::{Error, Result};
use crate::math::{Mat3, Vec3};
use crate::model::{DhConvention, JointKind, Model};

/// A rigid transform with symbolic entries: `p` and `r` of `T = [r p; 0 1]`.
#[derive(Clone, Debug, PartialEq)]
pub struct SymTransform {
    /// Rotation, row-major.
    pub r: [[Expr; 3]; 3],
    /// Translation.
    pub p: [Expr; 3],
}

impl SymTransform {
    /// The identity.
    pub fn identity() -> Self {
        let r =
            std::array::from_fn(|i| std::array::from_fn(|j| Expr::int(if i == j { 1 } else { 0 })));
        SymTransform {
            r,
            p: std::array::from_fn(|_| Expr::zero()),
        }
    }
    /// `self * o`.
    pub fn mul(&self, o: &SymTransform) -> SymTransform {
        let r = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let mut s = Sum::new();
                for k in 0..3 {
                    s.add_product(&self.r[i][k], &o.r[k][j]);
                }
                s.finish()
            })
        });
        let p = std::array::from_fn(|i| {
            let mut s = Sum::new();
            s.add(&self.p[i]);
            for k in 0..3 {
                s.add_product(&self.r[i][k], &o.p[k]);
            }
            s.finish()
        });
        SymTransform { r, p }
    }
    /// Rotation about z by the angle with cosine `c` and sine `s`.
    fn rot_z(c: &Expr, s: &Expr) -> Self {
        let mut t = Self::identity();
        t.r[0][0] = c.clone();
        t.r[0][1] = s.neg();
        t.r[1][0] = s.clone();
        t.r[1][1] = c.clone();
        t
    }
    /// Rotation about x by the angle with cosine `c` and sine `s`.
    fn rot_x(c: &Expr, s: &Expr) -> Self {
        let mut t = Self::identity();
        t.r[1][1] = c.clone();
        t.r[1][2] = s.neg();
        t.r[2][1] = s.clone();
        t.r[2][2] = c.clone();
        t
    }
    /// Translation by `v` along axis `axis`.
    fn along(axis: usize, v: &Expr) -> Self {
        let mut t = Self::identity();
        t.p[axis] = v.clone();
        t
    }
    /// `true` when a coefficient overflowed.
    pub fn overflowed(&self) -> bool {
        self.r.iter().flatten().chain(&self.p).any(Expr::overflowed)
    }
}

/// `x` as the exact decimal it was written as.
pub fn exact(x: f64, what: &str) -> Result<Expr> {
    Q::from_decimal_f64(x).map(Expr::constant).ok_or_else(|| {
        Error::Unsupported(format!(
            "{what} = {x:e} is not a decimal of at most 15 digits, so it has no exact form"
        ))
    })
}

/// The model's constants in a derivation: numbers (exact decimals), or
/// named parameters (`a2`, `m3`, `I2zz`, ...) with their values kept for
/// evaluation. A constant that is 0 stays 0 either way (structural zeros);
/// one with no exact decimal is a parameter either way.
#[derive(Clone, Debug, Default)]
pub struct Symbols {
    /// Keep the constants as named parameters.
    pub symbolic: bool,
    /// Parameter names, by index.
    pub names: Vec<String>,
    /// Parameter values (SI), by index.
    pub values: Vec<f64>,
    /// Whether each parameter is a length (m), by index.
    pub lengths: Vec<bool>,
}

impl Symbols {
    /// Constants as exact numbers.
    pub fn numeric() -> Self {
        Symbols::default()
    }
    /// Constants as named parameters.
    pub fn symbolic() -> Self {
        Symbols {
            symbolic: true,
            ..Symbols::default()
        }
    }
    /// The constant `name = value`: a parameter when symbolic and non-zero,
    /// else its exact decimal; a value that is no decimal of at most 15
    /// digits (one computed, such as a cylinder's inertia) stays a
    /// parameter too, its value listed with the result.
    pub fn constant(&mut self, name: &str, value: f64) -> Result<Expr> {
        self.named(name, value, false)
    }

    /// [`Symbols::constant`] for a length (m), which a printer may show in
    /// another unit.
    pub fn length(&mut self, name: &str, value: f64) -> Result<Expr> {
        self.named(name, value, true)
    }

    fn named(&mut self, name: &str, value: f64, length: bool) -> Result<Expr> {
        if !value.is_finite() {
            return Err(Error::Unsupported(format!(
                "{name} = {value} is not finite"
            )));
        }
        if value == 0.0 {
            return Ok(Expr::zero());
        }
        if !self.symbolic {
            if let Some(q) = Q::from_decimal_f64(value) {
                return Ok(Expr::constant(q));
            }
        }
        // the same constant named again (a second derivation): one parameter
        if let Some(i) = self.names.iter().position(|n| n == name) {
            if self.values[i] == value {
                return Ok(Expr::var(Var::Param(i as u16)));
            }
        }
        if self.names.len() >= u16::MAX as usize {
            return Err(Error::Unsupported("too many parameters".into()));
        }
        self.names.push(name.to_string());
        self.values.push(value);
        self.lengths.push(length);
        Ok(Expr::var(Var::Param((self.names.len() - 1) as u16)))
    }
}

/// The constant angles of a derivation that are not multiples of 15
/// degrees: each gets an angle index after the joints' and stays symbolic
/// inside sin and cos (`cos(theta2 + 37.4 deg)`), so identities stay exact.
#[derive(Clone, Debug, Default)]
pub struct ConstAngles {
    /// Number of joints: the first constant angle's index.
    pub joints: usize,
    /// The angles' values, rad.
    pub values: Vec<f64>,
}

impl ConstAngles {
    /// The frequency vector of `angle`, a new index unless an equal angle has one.
    fn freq(&mut self, angle: f64) -> Result<Freq> {
        let i = match self.values.iter().position(|v| *v == angle) {
            Some(i) => i,
            None => {
                self.values.push(angle);
                self.values.len() - 1
            }
        };
        if self.joints + i >= MAX_ANGLES {
            return Err(Error::Unsupported(format!(
                "closed forms hold at most {MAX_ANGLES} joint and constant angles"
            )));
        }
        Ok(unit_freq(self.joints + i, 1))
    }

    /// Exact cosine and sine of a constant angle: a multiple of 15 degrees
    /// (to 1e-12 rad) in closed form with `sqrt(2)` and `sqrt(3)`, any other
    /// angle as a symbolic constant angle.
    pub fn cos_sin(&mut self, angle: f64) -> Result<(Expr, Expr)> {
        let step = std::f64::consts::PI / 12.0;
        let k = (angle / step).round();
        if (angle - k * step).abs() <= 1e-12 {
            let k = (k as i64).rem_euclid(24) as usize;
            return Ok((cos_15(k), cos_15((k + 18) % 24)));
        }
        if !angle.is_finite() {
            return Err(Error::Unsupported(format!(
                "the angle {angle} is not finite"
            )));
        }
        let k = self.freq(angle)?;
        Ok((Expr::cos(k), Expr::sin(k)))
    }
}

/// `cos(k * 15 deg)`, exact: 1, (sqrt 6 + sqrt 2)/4, sqrt 3/2, sqrt 2/2, 1/2,
/// (sqrt 6 - sqrt 2)/4, 0 for k = 0..6, and their signs around the circle.
fn cos_15(k: usize) -> Expr {
    let (r2, r3) = (Expr::var(Var::Sqrt2), Expr::var(Var::Sqrt3));
    let quarter = Q::new(1, 4);
    let first = |m: usize| -> Expr {
        match m {
            0 => Expr::int(1),
            1 => r2.mul(&r3).add(&r2).scale(quarter),
            2 => r3.scale(Q::new(1, 2)),
            3 => r2.scale(Q::new(1, 2)),
            4 => Expr::constant(Q::new(1, 2)),
            5 => r2.mul(&r3).sub(&r2).scale(quarter),
            _ => Expr::zero(),
        }
    };
    match k {
        0..=6 => first(k),
        7..=12 => first(12 - k).neg(),
        13..=18 => first(k - 12).neg(),
        _ => first(24 - k),
    }
}

/// A constant 3x3 rotation, each entry a multiple-of-15-degrees cosine
/// value where it is one (to 1e-12), else its decimal.
fn exact_rotation(r: &Mat3, what: &str) -> Result<[[Expr; 3]; 3]> {
    let specials: Vec<(f64, Expr)> = (0..24)
        .map(|k| ((k as f64 * 15f64.to_radians()).cos(), cos_15(k)))
        .collect();
    let mut out: [[Expr; 3]; 3] = std::array::from_fn(|_| std::array::from_fn(|_| Expr::zero()));
    for i in 0..3 {
        for j in 0..3 {
            let x = r[(i, j)];
            out[i][j] = match specials.iter().find(|(v, _)| (v - x).abs() <= 1e-12) {
                Some((_, e)) => e.clone(),
                None => exact(x, &format!("{what} rotation ({i}, {j})"))?,
            };
        }
    }
    Ok(out)
}

/// A model's constant transform (base, tool) in exact form.
fn exact_transform(t: &crate::Se3, what: &str) -> Result<SymTransform> {
    let r = exact_rotation(&t.rotation, what)?;
    let v: Vec3 = t.translation;
    let p = [
        exact(v.x, &format!("{what} x"))?,
        exact(v.y, &format!("{what} y"))?,
        exact(v.z, &format!("{what} z"))?,
    ];
    Ok(SymTransform { r, p })
}

/// The frequency vector of joint `j` alone, times `sign`.
pub fn unit_freq(j: usize, sign: i8) -> Freq {
    let mut k = [0i8; MAX_ANGLES];
    k[j] = sign;
    k
}

/// One D-H row split around its joint: `step = pre * joint * post`, where
/// `joint` is the joint's own motion (`Rz(theta) Tz(d)`) and `pre`,
/// `post` are constant (standard: `post = Tx(a) Rx(alpha)`; modified:
/// `pre = Rx(alpha) Tx(a)`). In the frame after `joint` the joint's axis is
/// `z` through the origin, whatever the convention.
#[derive(Clone, Debug)]
pub struct DhStep {
    /// The constant transform before the joint.
    pub pre: SymTransform,
    /// The joint's motion.
    pub joint: SymTransform,
    /// The constant transform after the joint.
    pub post: SymTransform,
    /// A revolute joint (else prismatic).
    pub revolute: bool,
    /// `+1`, or `-1` for a joint that turns or slides against its axis.
    pub sign: i8,
}

/// The chain's transforms in closed form.
#[derive(Clone, Debug)]
pub struct SymChain {
    /// The rows split around their joints, the base and tool transforms and
    /// the constant angles: what the products below are formed from.
    pub dh: SymSteps,
    /// `T_world_i` for every joint's link frame {i} (the D-H frame at the
    /// distal end of link i), base to tip.
    pub t_world_link: Vec<SymTransform>,
    /// `T_world_tool`.
    pub t_world_tool: SymTransform,
}

/// A D-H chain's rows in closed form, split around their joints, without
/// the products [`sym_chain`] forms (what a recursion such as
/// [`newton_euler`](super::nea::newton_euler) needs).
#[derive(Clone, Debug)]
pub struct SymSteps {
    /// `T_world_base`, exact.
    pub t_world_base: SymTransform,
    /// Each row split around its joint, base to tip.
    pub steps: Vec<DhStep>,
    /// `T_flange_tool`, exact.
    pub t_flange_tool: SymTransform,
    /// The constant angles the steps hold.
    pub angles: ConstAngles,
}

/// The rows of `model`'s D-H table in closed form, lengths from `symbols`;
/// errors as [`sym_chain`].
pub fn sym_steps(model: &Model, symbols: &mut Symbols) -> Result<SymSteps> {
    let table = model.dh_table().ok_or_else(|| {
        Error::Unsupported(format!(
            "model `{}` is not a D-H chain: closed forms need a D-H table",
            model.name()
        ))
    })?;
    if table.rows.len() > MAX_ANGLES / 2 {
        return Err(Error::Unsupported(format!(
            "closed forms hold at most {} joints, model `{}` has {}",
            MAX_ANGLES / 2,
            model.name(),
            table.rows.len()
        )));
    }
    let mut angles = ConstAngles {
        joints: table.rows.len(),
        values: Vec::new(),
    };
    let t_world_base = exact_transform(model.t_world_base(), "the base transform")?;
    let mut steps = Vec::with_capacity(table.rows.len());
    for (j, row) in table.rows.iter().enumerate() {
        let sign: i8 = if row.flip { -1 } else { 1 };
        let (c_theta, s_theta, d) = match row.kind {
            JointKind::Revolute => {
                // theta = sign q + offset
                let (co, so) = angles.cos_sin(row.theta)?;
                let (cq, sq) = (Expr::cos(unit_freq(j, sign)), Expr::sin(unit_freq(j, sign)));
                let c = cq.mul(&co).sub(&sq.mul(&so));
                let s = sq.mul(&co).add(&cq.mul(&so));
                (c, s, symbols.length(&format!("d{}", j + 1), row.d)?)
            }
            JointKind::Prismatic => {
                let (c, s) = angles.cos_sin(row.theta)?;
                let q = Expr::var(Var::Q(j as u8)).scale(Q::int(sign as i128));
                (c, s, q.add(&symbols.length(&format!("d{}", j + 1), row.d)?))
            }
            other => {
                return Err(Error::Unsupported(format!(
                    "symbolic forms need revolute and prismatic joints; joint {} is {}",
                    j + 1,
                    other.as_str()
                )));
            }
        };
        let (c_alpha, s_alpha) = angles.cos_sin(row.alpha)?;
        let a = symbols.length(&format!("a{}", j + 1), row.a)?;
        let rz = SymTransform::rot_z(&c_theta, &s_theta);
        let tz = SymTransform::along(2, &d);
        let tx = SymTransform::along(0, &a);
        let rx = SymTransform::rot_x(&c_alpha, &s_alpha);
        let joint = rz.mul(&tz);
        let (pre, post) = match table.convention {
            DhConvention::Standard => (SymTransform::identity(), tx.mul(&rx)),
            DhConvention::Modified => (rx.mul(&tx), SymTransform::identity()),
        };
        steps.push(DhStep {
            pre,
            joint,
            post,
            revolute: row.kind == JointKind::Revolute,
            sign,
        });
    }
    let t_flange_tool = exact_transform(model.t_flange_tool(), "the tool transform")?;
    Ok(SymSteps {
        t_world_base,
        steps,
        t_flange_tool,
        angles,
    })
}

/// The D-H model's forward kinematics in closed form, its lengths `a_i`,
/// `d_i` from `symbols` (numbers, or parameters `a2`, `d1`, ...). Errors for
/// a model without a D-H table, with more than half of [`MAX_ANGLES`]
/// joints, or with a constant that has no exact form.
pub fn sym_chain(model: &Model, symbols: &mut Symbols) -> Result<SymChain> {
    let dh = sym_steps(model, symbols)?;
    let mut t = dh.t_world_base.clone();
    let mut t_world_link = Vec::with_capacity(dh.steps.len());
    for step in &dh.steps {
        t = t.mul(&step.pre.mul(&step.joint).mul(&step.post));
        t_world_link.push(t.clone());
    }
    let t_world_tool = t.mul(&dh.t_flange_tool);
    if t_world_tool.overflowed() {
        return Err(Error::Unsupported(
            "a coefficient of the closed form passed 38 digits; give the model's lengths with fewer digits".into(),
        ));
    }
    Ok(SymChain {
        dh,
        t_world_link,
        t_world_tool,
    })
}
