//! Time integrators for first-order systems `xdot = f(t, x)`.
//!
//! - [`Rk4Stepper`]: the classical fixed-step Runge–Kutta method of order 4
//!   (Hairer, Nørsett & Wanner, *Solving Ordinary Differential Equations I*,
//!   2nd ed., sec. II.1, table 1.2 "la méthode de Runge-Kutta").
//! - [`SemiImplicitEulerStepper`]: the symplectic Euler method for mechanical
//!   states `x = (q, v)`, `f = (v, a)`:
//!   `v_{k+1} = v_k + h a(t_k, q_k, v_k)`, `q_{k+1} = q_k + h v_{k+1}`
//!   (Hairer, Lubich & Wanner, *Geometric Numerical Integration*, sec. I.1.2).
//! - [`DormandPrinceStepper`]: the adaptive explicit Runge–Kutta pair 5(4) of
//!   Dormand & Prince (1980) with FSAL, the mixed absolute/relative error norm
//!   and step-size controller of Hairer–Nørsett–Wanner sec. II.4 (eqs 4.10–4.13),
//!   the automatic starting step of sec. II.4 ("Starting Step Size"), and the
//!   4th-order continuous extension of sec. II.6 (dense output, Hairer's
//!   `DOPRI5` code `CONTD5`).
//!
//! Every stepper allocates its stage buffers once, in its constructor, and
//! offers an interpolant over its last step ([`Stepper::interpolate`]): cubic
//! Hermite for the fixed-step methods, the continuous extension for
//! Dormand–Prince. [`solve_ode`] drives a stepper to report the state at
//! requested output times without forcing steps onto them.

// Stage formulas read best as indexed sums over the state.
#![allow(clippy::needless_range_loop)]

use crate::error::{Error, Result, StateComponent};

/// A first-order system `xdot = f(t, x)` of fixed dimension.
pub trait OdeSystem {
    /// Dimension of the state `x`.
    fn dim(&self) -> usize;
    /// Writes `f(t, x)` into `xdot` (both of length [`OdeSystem::dim`]).
    fn rhs(&mut self, t: f64, x: &[f64], xdot: &mut [f64]) -> Result<()>;
}

/// Counters of an integration run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepStats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps (adaptive methods only).
    pub rejected: usize,
    /// Evaluations of the right-hand side `f`.
    pub evaluations: usize,
    /// Starts and restarts (after a hard stop, a release, ...).
    pub restarts: usize,
}

impl StepStats {
    fn add(&mut self, o: &StepStats) {
        self.accepted += o.accepted;
        self.rejected += o.rejected;
        self.evaluations += o.evaluations;
        self.restarts += o.restarts;
    }
}

/// Which integrator to use and its settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Integrator {
    /// Classical fixed-step Runge–Kutta of order 4, step `dt` (s).
    Rk4 {
        /// Step, s (> 0).
        dt: f64,
    },
    /// Symplectic (semi-implicit) Euler for `x = (q, v)`, step `dt` (s).
    SemiImplicitEuler {
        /// Step, s (> 0).
        dt: f64,
    },
    /// Adaptive Dormand–Prince 5(4) with dense output.
    DormandPrince {
        /// Relative tolerance (> 0).
        rtol: f64,
        /// Absolute tolerance (> 0).
        atol: f64,
        /// Step floor, s (>= 0): a smaller wanted step is an [`Error::StepTooSmall`].
        h_min: f64,
        /// Largest step, s (> 0; `f64::INFINITY` for none).
        h_max: f64,
        /// First step, s; `None` picks one automatically (HNW II.4).
        h0: Option<f64>,
    },
}

impl Integrator {
    /// Dormand–Prince with tolerances `rtol`, `atol`, no step floor below
    /// `1e-14` s, no step cap and an automatic first step.
    pub fn dormand_prince(rtol: f64, atol: f64) -> Self {
        Integrator::DormandPrince {
            rtol,
            atol,
            h_min: 1e-14,
            h_max: f64::INFINITY,
            h0: None,
        }
    }

    /// Checks the settings (positive, finite steps and tolerances).
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(Error::InvalidArgument(m));
        match *self {
            Integrator::Rk4 { dt } | Integrator::SemiImplicitEuler { dt } => {
                if !(dt.is_finite() && dt > 0.0) {
                    return bad(format!(
                        "the time step dt must be finite and > 0 s, got {dt}"
                    ));
                }
            }
            Integrator::DormandPrince {
                rtol,
                atol,
                h_min,
                h_max,
                h0,
            } => {
                if !(rtol.is_finite() && rtol > 0.0) {
                    return bad(format!("rtol must be finite and > 0, got {rtol}"));
                }
                if !(atol.is_finite() && atol > 0.0) {
                    return bad(format!("atol must be finite and > 0, got {atol}"));
                }
                if !(h_min.is_finite() && h_min >= 0.0) {
                    return bad(format!("h_min must be finite and >= 0 s, got {h_min}"));
                }
                if h_max.is_nan() || h_max <= 0.0 || h_max < h_min {
                    return bad(format!(
                        "h_max must be > 0 s and >= h_min ({h_min}), got {h_max}"
                    ));
                }
                if let Some(h0) = h0 {
                    if !(h0.is_finite() && h0 > 0.0) {
                        return bad(format!("h0 must be finite and > 0 s, got {h0}"));
                    }
                }
            }
        }
        Ok(())
    }

    /// A stepper of this kind for states of dimension `dim` (allocates its buffers once).
    pub fn stepper(&self, dim: usize) -> Result<Box<dyn Stepper>> {
        self.validate()?;
        Ok(match *self {
            Integrator::Rk4 { dt } => Box::new(Rk4Stepper::new(dim, dt)?),
            Integrator::SemiImplicitEuler { dt } => {
                Box::new(SemiImplicitEulerStepper::new(dim, dt)?)
            }
            Integrator::DormandPrince { .. } => Box::new(DormandPrinceStepper::new(dim, *self)?),
        })
    }
}

/// A one-step integrator that advances a state and interpolates over its last step.
pub trait Stepper {
    /// Starts (or restarts) at `(t, x)`; evaluates `f(t, x)`.
    fn start(&mut self, sys: &mut dyn OdeSystem, t: f64, x: &[f64]) -> Result<()>;
    /// Takes one accepted step that ends at or before `t_limit` (> current time).
    fn step(&mut self, sys: &mut dyn OdeSystem, t_limit: f64) -> Result<()>;
    /// Current time (end of the last step).
    fn t(&self) -> f64;
    /// Start time of the last step (equals [`Stepper::t`] right after a start).
    fn t_prev(&self) -> f64;
    /// Current state.
    fn x(&self) -> &[f64];
    /// The state at `t` in `[t_prev, t]` from the step's interpolant, into `out`.
    fn interpolate(&self, t: f64, out: &mut [f64]);
    /// Counters since construction.
    fn stats(&self) -> StepStats;
}

fn check_finite(t: f64, x: &[f64]) -> Result<()> {
    match x.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Error::NonFiniteState {
            t,
            what: StateComponent::State(i),
            value: x[i],
        }),
    }
}

fn check_dim(sys: &dyn OdeSystem, dim: usize, x: &[f64]) -> Result<()> {
    if sys.dim() != dim || x.len() != dim {
        return Err(Error::InvalidArgument(format!(
            "state dimension mismatch: the stepper has {dim}, the system {}, the state {}",
            sys.dim(),
            x.len()
        )));
    }
    Ok(())
}

fn eval(
    sys: &mut dyn OdeSystem,
    stats: &mut StepStats,
    t: f64,
    x: &[f64],
    xdot: &mut [f64],
) -> Result<()> {
    stats.evaluations += 1;
    sys.rhs(t, x, xdot)?;
    match xdot.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Error::NonFiniteState {
            t,
            what: StateComponent::Derivative(i),
            value: xdot[i],
        }),
    }
}

/// Shared state of the fixed-step methods: the grid, both ends of the last
/// step with their derivatives (for the cubic Hermite interpolant).
#[derive(Clone, Debug)]
struct FixedGrid {
    dt: f64,
    t_base: f64,
    k: u64,
    t_prev: f64,
    t: f64,
    x_prev: Vec<f64>,
    f_prev: Vec<f64>,
    x: Vec<f64>,
    f: Vec<f64>,
    x_new: Vec<f64>,
    f_new: Vec<f64>,
    stats: StepStats,
    started: bool,
}

impl FixedGrid {
    fn new(dim: usize, dt: f64) -> Result<Self> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::InvalidArgument(format!(
                "the time step dt must be finite and > 0 s, got {dt}"
            )));
        }
        let z = vec![0.0; dim];
        Ok(FixedGrid {
            dt,
            t_base: 0.0,
            k: 0,
            t_prev: 0.0,
            t: 0.0,
            x_prev: z.clone(),
            f_prev: z.clone(),
            x: z.clone(),
            f: z.clone(),
            x_new: z.clone(),
            f_new: z,
            stats: StepStats::default(),
            started: false,
        })
    }

    fn start(&mut self, sys: &mut dyn OdeSystem, t: f64, x: &[f64]) -> Result<()> {
        check_dim(sys, self.x.len(), x)?;
        check_finite(t, x)?;
        self.x.copy_from_slice(x);
        self.x_prev.copy_from_slice(x);
        self.t = t;
        self.t_prev = t;
        self.t_base = t;
        self.k = 0;
        eval(sys, &mut self.stats, t, x, &mut self.f)?;
        self.f_prev.copy_from_slice(&self.f);
        self.stats.restarts += 1;
        self.started = true;
        Ok(())
    }

    /// The end of the next step on the grid `t_base + k dt`, not past `t_limit`.
    fn next_time(&self, t_limit: f64) -> Result<f64> {
        if !self.started {
            return Err(Error::InvalidArgument("the stepper was not started".into()));
        }
        if t_limit.is_nan() || t_limit <= self.t {
            return Err(Error::InvalidArgument(format!(
                "step limit {t_limit} s is not after the current time {} s",
                self.t
            )));
        }
        // u64 -> f64 is exact below 2^53 steps.
        let t_next = self.t_base + (self.k + 1) as f64 * self.dt;
        // Land on t_limit rather than leave a sliver of a step before it.
        if t_next >= t_limit - 1e-9 * self.dt {
            Ok(t_limit)
        } else {
            Ok(t_next)
        }
    }

    /// Evaluates f at the new end, checks it and makes it the current state.
    fn accept(&mut self, sys: &mut dyn OdeSystem, t_next: f64) -> Result<()> {
        check_finite(t_next, &self.x_new)?;
        eval(sys, &mut self.stats, t_next, &self.x_new, &mut self.f_new)?;
        std::mem::swap(&mut self.x_prev, &mut self.x);
        std::mem::swap(&mut self.x, &mut self.x_new);
        std::mem::swap(&mut self.f_prev, &mut self.f);
        std::mem::swap(&mut self.f, &mut self.f_new);
        self.t_prev = self.t;
        self.t = t_next;
        self.k += 1;
        self.stats.accepted += 1;
        Ok(())
    }

    /// Cubic Hermite interpolation from both ends and their derivatives.
    fn interpolate(&self, t: f64, out: &mut [f64]) {
        let h = self.t - self.t_prev;
        if h <= 0.0 {
            out.copy_from_slice(&self.x);
            return;
        }
        let s = ((t - self.t_prev) / h).clamp(0.0, 1.0);
        let s2 = s * s;
        let s3 = s2 * s;
        // h00 = 1 - h01: written as an increment, a constant component stays exact.
        let h10 = (s3 - 2.0 * s2 + s) * h;
        let h01 = -2.0 * s3 + 3.0 * s2;
        let h11 = (s3 - s2) * h;
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.x_prev[i]
                + h01 * (self.x[i] - self.x_prev[i])
                + h10 * self.f_prev[i]
                + h11 * self.f[i];
        }
    }
}

/// Classical Runge–Kutta of order 4 on a fixed grid `t0 + k dt` (HNW II.1).
/// Four evaluations of `f` per step (the first is the previous step's last).
#[derive(Clone, Debug)]
pub struct Rk4Stepper {
    g: FixedGrid,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
}

impl Rk4Stepper {
    /// A stepper for `dim`-dimensional states with step `dt` (> 0).
    pub fn new(dim: usize, dt: f64) -> Result<Self> {
        Ok(Rk4Stepper {
            g: FixedGrid::new(dim, dt)?,
            k2: vec![0.0; dim],
            k3: vec![0.0; dim],
            k4: vec![0.0; dim],
            tmp: vec![0.0; dim],
        })
    }
}

impl Stepper for Rk4Stepper {
    fn start(&mut self, sys: &mut dyn OdeSystem, t: f64, x: &[f64]) -> Result<()> {
        self.g.start(sys, t, x)
    }

    fn step(&mut self, sys: &mut dyn OdeSystem, t_limit: f64) -> Result<()> {
        let t_next = self.g.next_time(t_limit)?;
        let t = self.g.t;
        let h = t_next - t;
        let g = &mut self.g;
        let (x, k1) = (&g.x, &g.f);
        for i in 0..x.len() {
            self.tmp[i] = x[i] + 0.5 * h * k1[i];
        }
        eval(sys, &mut g.stats, t + 0.5 * h, &self.tmp, &mut self.k2)?;
        for i in 0..x.len() {
            self.tmp[i] = x[i] + 0.5 * h * self.k2[i];
        }
        eval(sys, &mut g.stats, t + 0.5 * h, &self.tmp, &mut self.k3)?;
        for i in 0..x.len() {
            self.tmp[i] = x[i] + h * self.k3[i];
        }
        eval(sys, &mut g.stats, t_next, &self.tmp, &mut self.k4)?;
        for i in 0..x.len() {
            g.x_new[i] =
                x[i] + h / 6.0 * (k1[i] + 2.0 * self.k2[i] + 2.0 * self.k3[i] + self.k4[i]);
        }
        g.accept(sys, t_next)
    }

    fn t(&self) -> f64 {
        self.g.t
    }
    fn t_prev(&self) -> f64 {
        self.g.t_prev
    }
    fn x(&self) -> &[f64] {
        &self.g.x
    }
    fn interpolate(&self, t: f64, out: &mut [f64]) {
        self.g.interpolate(t, out);
    }
    fn stats(&self) -> StepStats {
        self.g.stats
    }
}

/// Symplectic (semi-implicit) Euler for `x = (q, v)` with `f = (v, a)`
/// (Hairer–Lubich–Wanner I.1.2): `v' = v + h a(t, q, v)`, `q' = q + h v'`.
/// Order 1; on a Hamiltonian system with separable energy its energy error
/// stays bounded (no drift). One evaluation of `f` per step.
#[derive(Clone, Debug)]
pub struct SemiImplicitEulerStepper {
    g: FixedGrid,
}

impl SemiImplicitEulerStepper {
    /// A stepper for states `(q, v)` of even dimension `dim` with step `dt` (> 0).
    pub fn new(dim: usize, dt: f64) -> Result<Self> {
        if dim % 2 != 0 {
            return Err(Error::InvalidArgument(format!(
                "semi-implicit Euler needs a state (q, v) of even dimension, got {dim}"
            )));
        }
        Ok(SemiImplicitEulerStepper {
            g: FixedGrid::new(dim, dt)?,
        })
    }
}

impl Stepper for SemiImplicitEulerStepper {
    fn start(&mut self, sys: &mut dyn OdeSystem, t: f64, x: &[f64]) -> Result<()> {
        self.g.start(sys, t, x)
    }

    fn step(&mut self, sys: &mut dyn OdeSystem, t_limit: f64) -> Result<()> {
        let t_next = self.g.next_time(t_limit)?;
        let h = t_next - self.g.t;
        let g = &mut self.g;
        let n = g.x.len() / 2;
        for i in 0..n {
            let v = g.x[n + i] + h * g.f[n + i];
            g.x_new[n + i] = v;
            g.x_new[i] = g.x[i] + h * v;
        }
        g.accept(sys, t_next)
    }

    fn t(&self) -> f64 {
        self.g.t
    }
    fn t_prev(&self) -> f64 {
        self.g.t_prev
    }
    fn x(&self) -> &[f64] {
        &self.g.x
    }
    fn interpolate(&self, t: f64, out: &mut [f64]) {
        self.g.interpolate(t, out);
    }
    fn stats(&self) -> StepStats {
        self.g.stats
    }
}

// Dormand–Prince 5(4) coefficients (HNW II.5, table 5.2).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error coefficients: 5th-order weights minus the embedded 4th-order ones.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (HNW II.6; DOPRI5's CONTD5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

// Step-size controller (HNW II.4, eq 4.13): h_new = h min(FAC_MAX, max(FAC_MIN, SAFETY err^(-1/5))).
const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;

/// Adaptive Dormand–Prince 5(4) (HNW II.4–II.5) with FSAL (six new
/// evaluations per step), the error norm
/// `err = sqrt(1/n sum ((y1_i - y1hat_i) / (atol + rtol max(|y0_i|, |y1_i|)))^2)`,
/// accepted when `err <= 1`, the controller
/// `h_new = h min(10, max(0.2, 0.9 err^(-1/5)))` (no growth right after a
/// rejection), and the 4th-order dense output of HNW II.6.
#[derive(Clone, Debug)]
pub struct DormandPrinceStepper {
    rtol: f64,
    atol: f64,
    h_min: f64,
    h_max: f64,
    h0: Option<f64>,
    h: f64,
    t: f64,
    t_prev: f64,
    y: Vec<f64>,
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    k5: Vec<f64>,
    k6: Vec<f64>,
    k7: Vec<f64>,
    y_new: Vec<f64>,
    tmp: Vec<f64>,
    rcont: [Vec<f64>; 5],
    stats: StepStats,
    started: bool,
}

impl DormandPrinceStepper {
    /// A stepper for `dim`-dimensional states with the settings of an
    /// [`Integrator::DormandPrince`] (anything else is an error).
    pub fn new(dim: usize, settings: Integrator) -> Result<Self> {
        settings.validate()?;
        let Integrator::DormandPrince {
            rtol,
            atol,
            h_min,
            h_max,
            h0,
        } = settings
        else {
            return Err(Error::InvalidArgument(
                "DormandPrinceStepper needs Integrator::DormandPrince settings".into(),
            ));
        };
        let z = || vec![0.0; dim];
        Ok(DormandPrinceStepper {
            rtol,
            atol,
            h_min,
            h_max,
            h0,
            h: 0.0,
            t: 0.0,
            t_prev: 0.0,
            y: z(),
            k1: z(),
            k2: z(),
            k3: z(),
            k4: z(),
            k5: z(),
            k6: z(),
            k7: z(),
            y_new: z(),
            tmp: z(),
            rcont: [z(), z(), z(), z(), z()],
            stats: StepStats::default(),
            started: false,
        })
    }

    /// The step the controller proposes next, s.
    pub fn proposed_step(&self) -> f64 {
        self.h
    }

    fn norm_scaled(&self, v: &[f64], y: &[f64]) -> f64 {
        let n = v.len().max(1) as f64;
        let s: f64 = v
            .iter()
            .zip(y)
            .map(|(vi, yi)| {
                let r = vi / (self.atol + self.rtol * yi.abs());
                r * r
            })
            .sum();
        (s / n).sqrt()
    }

    /// The automatic starting step of HNW II.4 (uses one extra evaluation).
    fn initial_step(&mut self, sys: &mut dyn OdeSystem) -> Result<f64> {
        let d0 = self.norm_scaled(&self.y, &self.y);
        let d1 = self.norm_scaled(&self.k1, &self.y);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        let h0 = h0.min(self.h_max);
        for i in 0..self.y.len() {
            self.tmp[i] = self.y[i] + h0 * self.k1[i];
        }
        eval(sys, &mut self.stats, self.t + h0, &self.tmp, &mut self.k2)?;
        for i in 0..self.y.len() {
            self.k3[i] = self.k2[i] - self.k1[i];
        }
        let d2 = self.norm_scaled(&self.k3, &self.y) / h0;
        let dm = d1.max(d2);
        let h1 = if dm <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / dm).powf(0.2)
        };
        Ok((100.0 * h0).min(h1).min(self.h_max).max(self.h_min))
    }
}

impl Stepper for DormandPrinceStepper {
    fn start(&mut self, sys: &mut dyn OdeSystem, t: f64, x: &[f64]) -> Result<()> {
        check_dim(sys, self.y.len(), x)?;
        check_finite(t, x)?;
        self.y.copy_from_slice(x);
        self.t = t;
        self.t_prev = t;
        eval(sys, &mut self.stats, t, x, &mut self.k1)?;
        self.h = match self.h0 {
            Some(h) => h.min(self.h_max),
            None => self.initial_step(sys)?,
        };
        // Before the first step the interpolant is the constant state.
        for r in &mut self.rcont {
            r.fill(0.0);
        }
        self.rcont[0].copy_from_slice(x);
        self.stats.restarts += 1;
        self.started = true;
        Ok(())
    }

    fn step(&mut self, sys: &mut dyn OdeSystem, t_limit: f64) -> Result<()> {
        if !self.started {
            return Err(Error::InvalidArgument("the stepper was not started".into()));
        }
        if t_limit.is_nan() || t_limit <= self.t {
            return Err(Error::InvalidArgument(format!(
                "step limit {t_limit} s is not after the current time {} s",
                self.t
            )));
        }
        let n = self.y.len();
        let mut rejected_last = false;
        loop {
            let remaining = t_limit - self.t;
            // Below the floor, or so small that t + h == t.
            if (self.h < self.h_min || self.t + self.h == self.t) && self.h < remaining {
                return Err(Error::StepTooSmall {
                    t: self.t,
                    h: self.h,
                    h_min: self.h_min,
                });
            }
            // Take the remaining interval when the step would leave a sliver.
            let h = if self.h >= remaining * (1.0 - 1e-9) {
                remaining
            } else {
                self.h
            };
            let t = self.t;
            let t_new = if h == remaining { t_limit } else { t + h };
            let y = &self.y;
            for i in 0..n {
                self.tmp[i] = y[i] + h * A21 * self.k1[i];
            }
            eval(sys, &mut self.stats, t + C2 * h, &self.tmp, &mut self.k2)?;
            for i in 0..n {
                self.tmp[i] = y[i] + h * (A31 * self.k1[i] + A32 * self.k2[i]);
            }
            eval(sys, &mut self.stats, t + C3 * h, &self.tmp, &mut self.k3)?;
            for i in 0..n {
                self.tmp[i] = y[i] + h * (A41 * self.k1[i] + A42 * self.k2[i] + A43 * self.k3[i]);
            }
            eval(sys, &mut self.stats, t + C4 * h, &self.tmp, &mut self.k4)?;
            for i in 0..n {
                self.tmp[i] = y[i]
                    + h * (A51 * self.k1[i]
                        + A52 * self.k2[i]
                        + A53 * self.k3[i]
                        + A54 * self.k4[i]);
            }
            eval(sys, &mut self.stats, t + C5 * h, &self.tmp, &mut self.k5)?;
            for i in 0..n {
                self.tmp[i] = y[i]
                    + h * (A61 * self.k1[i]
                        + A62 * self.k2[i]
                        + A63 * self.k3[i]
                        + A64 * self.k4[i]
                        + A65 * self.k5[i]);
            }
            eval(sys, &mut self.stats, t_new, &self.tmp, &mut self.k6)?;
            for i in 0..n {
                self.y_new[i] = y[i]
                    + h * (A71 * self.k1[i]
                        + A73 * self.k3[i]
                        + A74 * self.k4[i]
                        + A75 * self.k5[i]
                        + A76 * self.k6[i]);
            }
            check_finite(t_new, &self.y_new)?;
            eval(sys, &mut self.stats, t_new, &self.y_new, &mut self.k7)?;
            // Scaled error norm (HNW II.4, eq 4.11).
            let mut sum = 0.0;
            for i in 0..n {
                let e = h
                    * (E1 * self.k1[i]
                        + E3 * self.k3[i]
                        + E4 * self.k4[i]
                        + E5 * self.k5[i]
                        + E6 * self.k6[i]
                        + E7 * self.k7[i]);
                let sc = self.atol + self.rtol * y[i].abs().max(self.y_new[i].abs());
                sum += (e / sc) * (e / sc);
            }
            let err = (sum / n.max(1) as f64).sqrt();
            let fac = if err == 0.0 {
                FAC_MAX
            } else {
                (SAFETY * err.powf(-0.2)).clamp(FAC_MIN, FAC_MAX)
            };
            if err <= 1.0 {
                // Dense output coefficients (CONTD5).
                for i in 0..n {
                    let ydiff = self.y_new[i] - y[i];
                    let bspl = h * self.k1[i] - ydiff;
                    self.rcont[0][i] = y[i];
                    self.rcont[1][i] = ydiff;
                    self.rcont[2][i] = bspl;
                    self.rcont[3][i] = ydiff - h * self.k7[i] - bspl;
                    self.rcont[4][i] = h
                        * (D1 * self.k1[i]
                            + D3 * self.k3[i]
                            + D4 * self.k4[i]
                            + D5 * self.k5[i]
                            + D6 * self.k6[i]
                            + D7 * self.k7[i]);
                }
                std::mem::swap(&mut self.y, &mut self.y_new);
                std::mem::swap(&mut self.k1, &mut self.k7);
                self.t_prev = t;
                self.t = t_new;
                self.stats.accepted += 1;
                let fac = if rejected_last { fac.min(1.0) } else { fac };
                let mut h_next = h * fac;
                // A step clipped to t_limit says nothing against the larger proposal.
                if h < self.h && fac >= 1.0 {
                    h_next = h_next.max(self.h);
                }
                self.h = h_next.min(self.h_max);
                return Ok(());
            }
            self.stats.rejected += 1;
            rejected_last = true;
            self.h = h * fac.min(1.0);
        }
    }

    fn t(&self) -> f64 {
        self.t
    }
    fn t_prev(&self) -> f64 {
        self.t_prev
    }
    fn x(&self) -> &[f64] {
        &self.y
    }
    fn interpolate(&self, t: f64, out: &mut [f64]) {
        let h = self.t - self.t_prev;
        if h <= 0.0 {
            out.copy_from_slice(&self.y);
            return;
        }
        let s = ((t - self.t_prev) / h).clamp(0.0, 1.0);
        let s1 = 1.0 - s;
        let r = &self.rcont;
        for (i, o) in out.iter_mut().enumerate() {
            *o = r[0][i] + s * (r[1][i] + s1 * (r[2][i] + s * (r[3][i] + s1 * r[4][i])));
        }
    }
    fn stats(&self) -> StepStats {
        self.stats
    }
}

/// States of an ODE at output times, from [`solve_ode`].
#[derive(Clone, Debug, PartialEq)]
pub struct OdeSolution {
    /// Output times, s.
    pub times: Vec<f64>,
    /// States, flat: sample `k` is `states[k * dim..(k + 1) * dim]`.
    pub states: Vec<f64>,
    /// State dimension.
    pub dim: usize,
    /// Step counters.
    pub stats: StepStats,
}

impl OdeSolution {
    /// The state at output sample `k`.
    pub fn state(&self, k: usize) -> &[f64] {
        &self.states[k * self.dim..(k + 1) * self.dim]
    }
}

/// Integrates `xdot = f(t, x)` from `(t0, x0)` and reports the state at each of
/// `output_times` (non-decreasing, each `>= t0`) from the stepper's
/// interpolant: steps are not forced onto output times. At most `max_steps`
/// accepted steps.
pub fn solve_ode(
    sys: &mut dyn OdeSystem,
    integrator: &Integrator,
    t0: f64,
    x0: &[f64],
    output_times: &[f64],
    max_steps: usize,
) -> Result<OdeSolution> {
    let dim = sys.dim();
    if x0.len() != dim {
        return Err(Error::InvalidArgument(format!(
            "the initial state has {} entries, the system {dim}",
            x0.len()
        )));
    }
    check_output_times(t0, output_times)?;
    let mut stepper = integrator.stepper(dim)?;
    stepper.start(sys, t0, x0)?;
    let mut states = vec![0.0; dim * output_times.len()];
    let t_end = output_times.last().copied().unwrap_or(t0);
    let mut k = 0;
    while k < output_times.len() && output_times[k] <= t0 {
        states[k * dim..(k + 1) * dim].copy_from_slice(x0);
        k += 1;
    }
    while k < output_times.len() {
        if stepper.stats().accepted >= max_steps {
            return Err(Error::TooManySteps {
                t: stepper.t(),
                steps: max_steps,
            });
        }
        stepper.step(sys, t_end)?;
        while k < output_times.len() && output_times[k] <= stepper.t() {
            stepper.interpolate(output_times[k], &mut states[k * dim..(k + 1) * dim]);
            k += 1;
        }
    }
    let mut stats = StepStats::default();
    stats.add(&stepper.stats());
    Ok(OdeSolution {
        times: output_times.to_vec(),
        states,
        dim,
        stats,
    })
}

/// An error unless `times` are finite, non-decreasing and `>= t0`.
pub(crate) fn check_output_times(t0: f64, times: &[f64]) -> Result<()> {
    let mut last = t0;
    for (k, &t) in times.iter().enumerate() {
        if !t.is_finite() || t < last {
            return Err(Error::InvalidArgument(format!(
                "output time {} ({t} s) must be finite, >= the start time {t0} s and not before the previous one",
                k + 1
            )));
        }
        last = t;
    }
    Ok(())
}
