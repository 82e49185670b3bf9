//! Integrators (orders, tolerances, dense output, step floor, symplectic
//! energy), controllers and the simulate loop (hard stops, events) on small
//! analytic systems, and on robots (the SCARA against the Pinocchio oracle).
// Figures (energy drift, errors, step counts) are printed for the record.
#![allow(clippy::print_stderr)]

use kinodyn::Error;
use kinodyn::math::DVec;
use kinodyn::simulation::{
    ComputedTorque, Controller, FeedForward, Integrator, LimitEventKind, LimitSide,
    MechanicalSystem, OdeSystem, Outputs, Pd, SeriesInterpolation, SimOptions, TorqueSeries,
    ZeroTorque, simulate_system, solve_ode,
};
use kinodyn::trajectory::{JointTrajectory, TrajectoryPoint};

// ---------------------------------------------------------------- ODE systems

/// y' = -y, y(0) = 1: y = exp(-t).
struct Decay;
impl OdeSystem for Decay {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, x: &[f64], xdot: &mut [f64]) -> kinodyn::Result<()> {
        xdot[0] = -x[0];
        Ok(())
    }
}

/// x'' = -w^2 x as (x, v): x = cos(w t), v = -w sin(w t) from (1, 0).
struct Oscillator {
    w: f64,
}
impl OdeSystem for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, x: &[f64], xdot: &mut [f64]) -> kinodyn::Result<()> {
        xdot[0] = x[1];
        xdot[1] = -self.w * self.w * x[0];
        Ok(())
    }
}

/// y' = -1e9 (y - cos t): stiff.
struct Stiff;
impl OdeSystem for Stiff {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, x: &[f64], xdot: &mut [f64]) -> kinodyn::Result<()> {
        xdot[0] = -1e9 * (x[0] - t.cos());
        Ok(())
    }
}

/// y' = y^2, y(0) = 1: blows up at t = 1.
struct BlowUp;
impl OdeSystem for BlowUp {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, x: &[f64], xdot: &mut [f64]) -> kinodyn::Result<()> {
        xdot[0] = x[0] * x[0];
        Ok(())
    }
}

fn dp(tol: f64) -> Integrator {
    Integrator::dormand_prince(tol, tol)
}

#[test]
fn rk4_error_ratio_is_16_when_halving_the_step() {
    let mut errs = Vec::new();
    for dt in [0.1, 0.05, 0.025] {
        let sol = solve_ode(
            &mut Decay,
            &Integrator::Rk4 { dt },
            0.0,
            &[1.0],
            &[2.0],
            1000,
        )
        .unwrap();
        errs.push((sol.state(0)[0] - (-2.0_f64).exp()).abs());
    }
    for w in errs.windows(2) {
        let ratio = w[0] / w[1];
        assert!((ratio - 16.0).abs() < 1.0, "ratio {ratio}, errors {errs:?}");
    }
    // The oscillator too.
    let err = |dt: f64| {
        let sol = solve_ode(
            &mut Oscillator { w: 1.0 },
            &Integrator::Rk4 { dt },
            0.0,
            &[1.0, 0.0],
            &[3.0],
            1000,
        )
        .unwrap();
        let x = sol.state(0);
        (x[0] - 3.0_f64.cos()).hypot(x[1] + 3.0_f64.sin())
    };
    let ratio = err(0.1) / err(0.05);
    assert!((ratio - 16.0).abs() < 1.5, "oscillator ratio {ratio}");
}

#[test]
fn semi_implicit_euler_is_first_order() {
    let err = |dt: f64| {
        let sol = solve_ode(
            &mut Oscillator { w: 1.0 },
            &Integrator::SemiImplicitEuler { dt },
            0.0,
            &[1.0, 0.0],
            &[1.0],
            100000,
        )
        .unwrap();
        (sol.state(0)[0] - 1.0_f64.cos()).abs()
    };
    let ratio = err(0.01) / err(0.005);
    assert!((ratio - 2.0).abs() < 0.1, "ratio {ratio}");
}

#[test]
fn semi_implicit_euler_keeps_the_oscillator_energy_bounded() {
    // 100 000 steps of h = 0.05 (t = 5000 s, ~800 periods): energy error stays
    // within O(h) and does not drift; explicit Euler would grow it by exp(h^2 N) ~ e^250.
    let h = 0.05;
    let times: Vec<f64> = (0..=5000).map(f64::from).collect();
    let sol = solve_ode(
        &mut Oscillator { w: 1.0 },
        &Integrator::SemiImplicitEuler { dt: h },
        0.0,
        &[1.0, 0.0],
        &times,
        200_000,
    )
    .unwrap();
    let energy = |k: usize| {
        let x = sol.state(k);
        0.5 * (x[0] * x[0] + x[1] * x[1])
    };
    let dev: Vec<f64> = (0..times.len())
        .map(|k| (energy(k) - 0.5).abs() / 0.5)
        .collect();
    let first = dev[..500].iter().cloned().fold(0.0, f64::max);
    let last = dev[4500..].iter().cloned().fold(0.0, f64::max);
    assert!(
        first < h && last < h,
        "relative energy error {first} (start), {last} (end)"
    );
    assert!(last < 1.2 * first, "energy drifts: {first} -> {last}");
}

#[test]
fn dormand_prince_error_follows_the_tolerance() {
    let mut last = f64::INFINITY;
    for tol in [1e-4, 1e-6, 1e-8, 1e-10, 1e-12] {
        let sol = solve_ode(
            &mut Oscillator { w: 1.0 },
            &dp(tol),
            0.0,
            &[1.0, 0.0],
            &[10.0],
            1_000_000,
        )
        .unwrap();
        let x = sol.state(0);
        let err = (x[0] - 10.0_f64.cos())
            .abs()
            .max((x[1] + 10.0_f64.sin()).abs());
        assert!(err < 50.0 * tol, "tol {tol}: error {err}");
        assert!(err < last, "tol {tol}: error {err} did not decrease");
        last = err;
        let sol = solve_ode(&mut Decay, &dp(tol), 0.0, &[1.0], &[5.0], 1_000_000).unwrap();
        let err = (sol.state(0)[0] - (-5.0_f64).exp()).abs();
        assert!(err < 10.0 * tol, "decay tol {tol}: error {err}");
    }
}

#[test]
fn dormand_prince_dense_output_is_accurate_between_steps() {
    let tol = 1e-10;
    let times: Vec<f64> = (0..=2000).map(|k| f64::from(k) * 0.005).collect();
    let sol = solve_ode(
        &mut Oscillator { w: 2.0 },
        &dp(tol),
        0.0,
        &[1.0, 0.0],
        &times,
        1_000_000,
    )
    .unwrap();
    // Outputs were not forced: far fewer steps than samples.
    assert!(sol.stats.accepted < 500, "{:?}", sol.stats);
    let mut worst = 0.0_f64;
    for (k, &t) in times.iter().enumerate() {
        let x = sol.state(k);
        worst = worst
            .max((x[0] - (2.0 * t).cos()).abs())
            .max((x[1] + 2.0 * (2.0 * t).sin()).abs());
    }
    assert!(worst < 100.0 * tol, "dense output error {worst}");
    // FSAL: six evaluations per attempted step, plus start and the initial-step probe.
    let attempted = sol.stats.accepted + sol.stats.rejected;
    assert_eq!(sol.stats.evaluations, 6 * attempted + 2);
}

#[test]
fn dormand_prince_dense_output_is_fourth_order() {
    // One fixed step h from (1, 0); interpolate at mid-step; error scales ~h^5 locally.
    let err = |h: f64| {
        let integ = Integrator::DormandPrince {
            rtol: 1.0,
            atol: 1.0,
            h_min: 0.0,
            h_max: h,
            h0: Some(h),
        };
        let sol = solve_ode(
            &mut Oscillator { w: 1.0 },
            &integ,
            0.0,
            &[1.0, 0.0],
            &[0.37 * h, h],
            10,
        )
        .unwrap();
        (sol.state(0)[0] - (0.37 * h).cos()).abs()
    };
    let ratio = err(0.2) / err(0.1);
    assert!(
        ratio > 24.0,
        "local dense-output error ratio {ratio} (expect ~32)"
    );
}

#[test]
fn dormand_prince_stops_at_the_step_floor_on_a_stiff_problem() {
    let integ = Integrator::DormandPrince {
        rtol: 1e-6,
        atol: 1e-9,
        h_min: 1e-6,
        h_max: 1.0,
        h0: None,
    };
    let err = solve_ode(&mut Stiff, &integ, 0.0, &[1.0], &[1.0], 1_000_000).unwrap_err();
    match err {
        Error::StepTooSmall { t, h, h_min } => {
            assert!(
                h < h_min && h_min == 1e-6 && (0.0..1.0).contains(&t),
                "t {t}, h {h}"
            );
        }
        e => panic!("expected StepTooSmall, got {e}"),
    }
    let msg = solve_ode(&mut Stiff, &integ, 0.0, &[1.0], &[1.0], 1_000_000)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("below the minimum step"), "{msg}");
}

#[test]
fn step_cap_and_non_finite_state_are_errors() {
    let e = solve_ode(
        &mut Decay,
        &Integrator::Rk4 { dt: 0.01 },
        0.0,
        &[1.0],
        &[10.0],
        100,
    )
    .unwrap_err();
    assert!(matches!(e, Error::TooManySteps { steps: 100, .. }), "{e}");
    let e = solve_ode(
        &mut BlowUp,
        &Integrator::Rk4 { dt: 0.01 },
        0.0,
        &[1.0],
        &[2.0],
        1000,
    )
    .unwrap_err();
    match e {
        Error::NonFiniteState { t, .. } => assert!(t > 0.99 && t < 2.0, "t {t}"),
        e => panic!("expected NonFiniteState, got {e}"),
    }
}

#[test]
fn invalid_integrator_settings_are_errors() {
    for integ in [
        Integrator::Rk4 { dt: 0.0 },
        Integrator::SemiImplicitEuler { dt: -1.0 },
        Integrator::Rk4 { dt: f64::NAN },
        Integrator::dormand_prince(0.0, 1e-6),
        Integrator::dormand_prince(1e-6, -1.0),
        Integrator::DormandPrince {
            rtol: 1e-6,
            atol: 1e-6,
            h_min: 1.0,
            h_max: 0.5,
            h0: None,
        },
        Integrator::DormandPrince {
            rtol: 1e-6,
            atol: 1e-6,
            h_min: 0.0,
            h_max: 1.0,
            h0: Some(0.0),
        },
    ] {
        let e = solve_ode(&mut Decay, &integ, 0.0, &[1.0], &[1.0], 10).unwrap_err();
        assert!(matches!(e, Error::InvalidArgument(_)), "{integ:?}: {e}");
    }
    assert!(
        solve_ode(
            &mut Oscillator { w: 1.0 },
            &Integrator::SemiImplicitEuler { dt: 0.1 },
            0.0,
            &[1.0],
            &[1.0],
            10
        )
        .is_err()
    );
    assert!(solve_ode(&mut Decay, &dp(1e-6), 0.0, &[1.0], &[1.0, 0.5], 10).is_err());
}

// ------------------------------------------------------- mechanical systems

/// `M qdd + K q = tau + f` with constant M, diagonal K, constant force f.
struct Linear {
    m: Vec<f64>,
    k: Vec<f64>,
    f: Vec<f64>,
    limits: Vec<Option<(f64, f64)>>,
}

impl Linear {
    fn n(&self) -> usize {
        self.k.len()
    }
    fn mass(&self) -> kinodyn::math::DMat {
        kinodyn::math::DMat::from_row_slice(self.n(), self.n(), &self.m)
    }
}

impl MechanicalSystem for Linear {
    fn dof(&self) -> usize {
        self.n()
    }
    fn position_limits(&self, joint: usize) -> Option<(f64, f64)> {
        self.limits[joint]
    }
    fn forward_dynamics(
        &mut self,
        q: &[f64],
        _qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> kinodyn::Result<()> {
        let rhs = DVec::from_iterator(
            self.n(),
            (0..self.n()).map(|i| tau[i] + self.f[i] - self.k[i] * q[i]),
        );
        let sol = self.mass().lu().solve(&rhs).unwrap();
        qdd.copy_from_slice(sol.as_slice());
        Ok(())
    }
    fn inverse_dynamics(
        &mut self,
        q: &[f64],
        _qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    ) -> kinodyn::Result<()> {
        let mq = self.mass() * DVec::from_column_slice(qdd);
        for i in 0..self.n() {
            tau[i] = mq[i] + self.k[i] * q[i] - self.f[i];
        }
        Ok(())
    }
    fn energy(&mut self, q: &[f64], qd: &[f64]) -> kinodyn::Result<Option<f64>> {
        let v = DVec::from_column_slice(qd);
        let t = 0.5 * v.dot(&(self.mass() * &v));
        let u: f64 = (0..self.n())
            .map(|i| 0.5 * self.k[i] * q[i] * q[i] - self.f[i] * q[i])
            .sum();
        Ok(Some(t + u))
    }
}

/// A pendulum `m l^2 qdd + m g l sin q = tau`, q = 0 hanging down.
struct Pendulum {
    m: f64,
    l: f64,
    g: f64,
}

impl MechanicalSystem for Pendulum {
    fn dof(&self) -> usize {
        1
    }
    fn position_limits(&self, _joint: usize) -> Option<(f64, f64)> {
        None
    }
    fn forward_dynamics(
        &mut self,
        q: &[f64],
        _qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> kinodyn::Result<()> {
        qdd[0] = (tau[0] - self.m * self.g * self.l * q[0].sin()) / (self.m * self.l * self.l);
        Ok(())
    }
    fn inverse_dynamics(
        &mut self,
        q: &[f64],
        _qd: &[f64],
        qdd: &[f64],
        tau: &mut [f64],
    ) -> kinodyn::Result<()> {
        tau[0] = self.m * self.l * self.l * qdd[0] + self.m * self.g * self.l * q[0].sin();
        Ok(())
    }
    fn energy(&mut self, q: &[f64], qd: &[f64]) -> kinodyn::Result<Option<f64>> {
        Ok(Some(
            0.5 * self.m * self.l * self.l * qd[0] * qd[0] - self.m * self.g * self.l * q[0].cos(),
        ))
    }
}

fn pendulum() -> Pendulum {
    Pendulum {
        m: 1.3,
        l: 0.7,
        g: 9.81,
    }
}

/// Per joint a quintic rest-to-rest move from `a` to `b` over `duration`.
pub struct Quintic {
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    pub duration: f64,
}

impl JointTrajectory for Quintic {
    fn dof(&self) -> usize {
        self.a.len()
    }
    fn duration(&self) -> f64 {
        self.duration
    }
    fn eval(&self, t: f64, out: &mut TrajectoryPoint) {
        let tt = self.duration;
        let s = (t / tt).clamp(0.0, 1.0);
        let inside = t > 0.0 && t < tt;
        let p = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
        let dp = (30.0 * s * s - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / tt;
        let ddp = (60.0 * s - 180.0 * s * s + 120.0 * s.powi(3)) / (tt * tt);
        let dddp = (60.0 - 360.0 * s + 360.0 * s * s) / (tt * tt * tt);
        for j in 0..self.a.len() {
            let d = self.b[j] - self.a[j];
            out.q[j] = self.a[j] + d * p;
            out.qd[j] = if inside { d * dp } else { 0.0 };
            out.qdd[j] = if inside { d * ddp } else { 0.0 };
            out.jerk[j] = if inside { d * dddp } else { 0.0 };
        }
    }
}

fn opts(integrator: Integrator, t_end: f64, n: usize) -> SimOptions {
    SimOptions {
        outputs: Outputs::Count(n),
        ..SimOptions::new(integrator, t_end)
    }
}

#[test]
fn passive_pendulum_conserves_energy_with_dormand_prince() {
    let mut sys = pendulum();
    let o = opts(dp(1e-12), 5.0, 501);
    let r = simulate_system(&mut sys, &mut ZeroTorque, &[1.2], &[0.0], &o, None).unwrap();
    let e = r.energies(&mut sys).unwrap().unwrap();
    let drift = e
        .iter()
        .map(|v| (v - e[0]).abs() / e[0].abs())
        .fold(0.0, f64::max);
    assert!(drift < 1e-10, "relative energy drift {drift:e}");
    assert!(r.events.is_empty());
    assert!(r.tau.iter().all(|t| *t == 0.0));
    // RK4 at dt = 1e-3 agrees with DP to ~1e-10.
    let r4 = simulate_system(
        &mut sys,
        &mut ZeroTorque,
        &[1.2],
        &[0.0],
        &opts(Integrator::Rk4 { dt: 1e-3 }, 5.0, 501),
        None,
    )
    .unwrap();
    let diff =
        r.q.iter()
            .zip(&r4.q)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
    assert!(diff < 1e-9, "RK4 vs DP {diff:e}");
    assert_eq!(r4.stats.accepted, 5000);
}

#[test]
fn feed_forward_reproduces_the_reference() {
    let reference = Quintic {
        a: vec![0.1],
        b: vec![1.4],
        duration: 1.5,
    };
    let mut sys = pendulum();
    let mut ff = FeedForward::new(&reference);
    let r = simulate_system(
        &mut sys,
        &mut ff,
        &[0.1],
        &[0.0],
        &opts(dp(1e-12), 2.0, 401),
        None,
    )
    .unwrap();
    let err = r.tracking_error(&reference).unwrap();
    assert!(err[0] < 1e-6, "feed-forward error {err:?}");
}

#[test]
fn computed_torque_converges_from_a_perturbed_start() {
    let reference = Quintic {
        a: vec![0.1, -0.2],
        b: vec![1.0, 0.5],
        duration: 2.0,
    };
    let mut sys = Linear {
        m: vec![2.0, 0.5, 0.5, 1.0],
        k: vec![3.0, 1.0],
        f: vec![0.0, -2.0],
        limits: vec![None, None],
    };
    let mut ct = ComputedTorque::critically_damped(&reference, 8.0).unwrap();
    let r = simulate_system(
        &mut sys,
        &mut ct,
        &[0.3, -0.4],
        &[0.5, 0.0],
        &opts(dp(1e-10), 3.0, 301),
        None,
    )
    .unwrap();
    let last = r.len() - 1;
    for j in 0..2 {
        let e = (r.q_at(last)[j] - reference.b[j]).abs();
        assert!(e < 1e-6, "joint {j}: final error {e:e}");
    }
    // The error obeys e'' + 16 e' + 64 e = 0: e(t) = (e0 + (e0' + 8 e0) t) exp(-8 t).
    let mut p = TrajectoryPoint::zeros(2);
    for (k, &t) in r.times.iter().enumerate() {
        reference.eval(t, &mut p);
        let e0 = [0.3 - 0.1, -0.4 + 0.2];
        let ed0 = [0.5, 0.0];
        for j in 0..2 {
            let exact = (e0[j] + (ed0[j] + 8.0 * e0[j]) * t) * (-8.0 * t).exp();
            let got = r.q_at(k)[j] - p.q[j];
            assert!(
                (got - exact).abs() < 1e-7,
                "t {t} joint {j}: {got} vs {exact}"
            );
        }
    }
}

#[test]
fn pd_with_gravity_compensation_regulates_the_pendulum() {
    let reference = Quintic {
        a: vec![0.8],
        b: vec![0.8],
        duration: 1.0,
    };
    let mut sys = pendulum();
    let mut pd = Pd::new(&reference, &[40.0], &[8.0], true).unwrap();
    let r = simulate_system(
        &mut sys,
        &mut pd,
        &[0.0],
        &[0.0],
        &opts(dp(1e-9), 10.0, 11),
        None,
    )
    .unwrap();
    assert!((r.q_at(10)[0] - 0.8).abs() < 1e-6, "{}", r.q_at(10)[0]);
    // Without gravity compensation it settles short by g(q)/Kp.
    let mut pd = Pd::new(&reference, &[40.0], &[8.0], false).unwrap();
    let r = simulate_system(
        &mut sys,
        &mut pd,
        &[0.0],
        &[0.0],
        &opts(dp(1e-9), 10.0, 11),
        None,
    )
    .unwrap();
    let q = r.q_at(10)[0];
    let residual = 40.0 * (0.8 - q) - 1.3 * 9.81 * 0.7 * q.sin();
    assert!(
        q < 0.8 - 0.05 && residual.abs() < 1e-5,
        "q {q}, residual {residual}"
    );
    assert!(Pd::new(&reference, &[1.0, 2.0], &[1.0], true).is_err());
    assert!(ComputedTorque::new(&reference, &[-1.0], &[1.0]).is_err());
}

#[test]
fn torque_series_interpolates_and_holds() {
    let s = TorqueSeries::new(
        vec![0.0, 1.0, 3.0],
        vec![0.0, 10.0, 2.0, 20.0, 4.0, 0.0],
        2,
        SeriesInterpolation::Linear,
    )
    .unwrap();
    let mut tau = [0.0; 2];
    s.eval(-1.0, &mut tau);
    assert_eq!(tau, [0.0, 10.0]);
    s.eval(0.5, &mut tau);
    assert_eq!(tau, [1.0, 15.0]);
    s.eval(2.0, &mut tau);
    assert_eq!(tau, [3.0, 10.0]);
    s.eval(5.0, &mut tau);
    assert_eq!(tau, [4.0, 0.0]);
    let z = TorqueSeries::new(
        vec![0.0, 1.0, 3.0],
        vec![0.0, 10.0, 2.0, 20.0, 4.0, 0.0],
        2,
        SeriesInterpolation::ZeroOrderHold,
    )
    .unwrap();
    z.eval(2.9, &mut tau);
    assert_eq!(tau, [2.0, 20.0]);
    z.eval(1.0, &mut tau);
    assert_eq!(tau, [2.0, 20.0]);
    assert!(
        TorqueSeries::new(
            vec![0.0, 0.0],
            vec![0.0, 0.0],
            1,
            SeriesInterpolation::Linear
        )
        .is_err()
    );
    assert!(TorqueSeries::new(vec![0.0, 1.0], vec![0.0], 1, SeriesInterpolation::Linear).is_err());
    assert!(
        TorqueSeries::new(
            vec![0.0, 1.0],
            vec![0.0, f64::NAN],
            1,
            SeriesInterpolation::Linear
        )
        .is_err()
    );
}

#[test]
fn a_constant_torque_series_drives_a_free_mass() {
    // m = 2, tau = 3 from t = 0: q = 0.75 t^2.
    let mut sys = Linear {
        m: vec![2.0],
        k: vec![0.0],
        f: vec![0.0],
        limits: vec![None],
    };
    let mut s = TorqueSeries::new(
        vec![0.0, 10.0],
        vec![3.0, 3.0],
        1,
        SeriesInterpolation::Linear,
    )
    .unwrap();
    for integ in [Integrator::Rk4 { dt: 0.01 }, dp(1e-10)] {
        let r = simulate_system(
            &mut sys,
            &mut s,
            &[0.0],
            &[0.0],
            &opts(integ, 2.0, 21),
            None,
        )
        .unwrap();
        for (k, &t) in r.times.iter().enumerate() {
            assert!(
                (r.q_at(k)[0] - 0.75 * t * t).abs() < 1e-9,
                "{integ:?} t {t}"
            );
            assert_eq!(r.tau_at(k)[0], 3.0);
        }
    }
}

#[test]
fn a_falling_mass_stops_at_its_limit_and_stays() {
    // qdd = g until q = 0.2: stop at t = sqrt(0.4 / g), speed sqrt(0.4 g); one event, then rest.
    let g = 9.81;
    let mut sys = Linear {
        m: vec![0.15],
        k: vec![0.0],
        f: vec![0.15 * g],
        limits: vec![Some((-0.1, 0.2))],
    };
    for integ in [
        dp(1e-10),
        Integrator::Rk4 { dt: 1e-3 },
        Integrator::SemiImplicitEuler { dt: 1e-4 },
    ] {
        let r = simulate_system(
            &mut sys,
            &mut ZeroTorque,
            &[0.0],
            &[0.0],
            &opts(integ, 1.0, 101),
            None,
        )
        .unwrap();
        assert_eq!(r.events.len(), 1, "{integ:?}: {:?}", r.events);
        let ev = r.events[0];
        let t_hit = (0.4 / g).sqrt();
        let tol = if matches!(integ, Integrator::SemiImplicitEuler { .. }) {
            1e-4
        } else {
            1e-8
        };
        assert_eq!(
            (ev.joint, ev.side, ev.kind, ev.position),
            (0, LimitSide::Upper, LimitEventKind::Stop, 0.2)
        );
        assert!(
            (ev.time - t_hit).abs() < tol,
            "{integ:?}: stop at {} vs {t_hit}",
            ev.time
        );
        assert!(
            (ev.velocity - (0.4 * g).sqrt()).abs() < 1e3 * tol,
            "{integ:?}: impact speed {}",
            ev.velocity
        );
        for (k, &t) in r.times.iter().enumerate() {
            if t < t_hit - 1e-6 {
                assert!(
                    (r.q_at(k)[0] - 0.5 * g * t * t).abs() < 1e3 * tol,
                    "{integ:?} t {t}"
                );
            } else if t > t_hit {
                assert_eq!((r.q_at(k)[0], r.qd_at(k)[0]), (0.2, 0.0), "{integ:?} t {t}");
            }
        }
    }
}

#[test]
fn a_spring_bounces_off_a_stop_and_comes_back() {
    // x'' = -x from (0, 1); stop at 0.5: hit at pi/6, then released at once (the
    // spring pulls away), then x = 0.5 cos(t - pi/6).
    let mut sys = Linear {
        m: vec![1.0],
        k: vec![1.0],
        f: vec![0.0],
        limits: vec![Some((-1.0, 0.5))],
    };
    let r = simulate_system(
        &mut sys,
        &mut ZeroTorque,
        &[0.0],
        &[1.0],
        &opts(dp(1e-11), 3.0, 301),
        None,
    )
    .unwrap();
    let kinds: Vec<_> = r.events.iter().map(|e| (e.kind, e.side)).collect();
    assert_eq!(
        kinds,
        [
            (LimitEventKind::Stop, LimitSide::Upper),
            (LimitEventKind::Release, LimitSide::Upper)
        ]
    );
    let t_hit = std::f64::consts::FRAC_PI_6;
    assert!((r.events[0].time - t_hit).abs() < 1e-9, "{:?}", r.events);
    assert!((r.events[0].velocity - t_hit.cos()).abs() < 1e-9);
    for (k, &t) in r.times.iter().enumerate() {
        let exact = if t <= t_hit {
            t.sin()
        } else {
            0.5 * (t - t_hit).cos()
        };
        assert!(
            (r.q_at(k)[0] - exact).abs() < 1e-8,
            "t {t}: {} vs {exact}",
            r.q_at(k)[0]
        );
    }
}

#[test]
fn a_stop_conserves_the_free_joints_momentum() {
    // Joint 0 pushed into its upper stop by a constant force; joint 1 unforced.
    // With constant M, p1 = M10 qd0 + M11 qd1 is conserved through the impact
    // and while joint 0 is held; afterwards qd1 = p1 / M11.
    let m = vec![2.0, 0.6, 0.6, 1.0];
    let mut sys = Linear {
        m: m.clone(),
        k: vec![0.0, 0.0],
        f: vec![5.0, 0.0],
        limits: vec![Some((-1.0, 0.3)), None],
    };
    let r = simulate_system(
        &mut sys,
        &mut ZeroTorque,
        &[0.0, 0.0],
        &[0.5, -0.2],
        &opts(dp(1e-11), 2.0, 201),
        None,
    )
    .unwrap();
    assert_eq!(r.events.len(), 1, "{:?}", r.events);
    let p1 = |k: usize| m[2] * r.qd_at(k)[0] + m[3] * r.qd_at(k)[1];
    let p0 = p1(0);
    for k in 0..r.len() {
        assert!(
            (p1(k) - p0).abs() < 1e-9,
            "t {}: p1 {} vs {p0}",
            r.times[k],
            p1(k)
        );
        if r.times[k] > r.events[0].time {
            assert_eq!(r.q_at(k)[0], 0.3);
            assert!((r.qd_at(k)[1] - p0 / m[3]).abs() < 1e-9);
        }
    }
}

#[test]
fn progress_is_reported_up_to_one() {
    let mut sys = pendulum();
    let mut seen = Vec::new();
    let mut cb = |f: f64| seen.push(f);
    simulate_system(
        &mut sys,
        &mut ZeroTorque,
        &[0.3],
        &[0.0],
        &opts(Integrator::Rk4 { dt: 1e-3 }, 1.0, 11),
        Some(&mut cb),
    )
    .unwrap();
    assert!(
        seen.len() >= 50 && seen.len() <= 102,
        "{} calls",
        seen.len()
    );
    assert!(seen.windows(2).all(|w| w[0] <= w[1]));
    assert_eq!(seen.last(), Some(&1.0));
}

#[test]
fn simulate_rejects_bad_input() {
    let mut sys = Linear {
        m: vec![1.0],
        k: vec![1.0],
        f: vec![0.0],
        limits: vec![Some((-1.0, 0.5))],
    };
    let base = opts(dp(1e-8), 1.0, 11);
    let mut run = |q0: &[f64], o: &SimOptions| {
        simulate_system(&mut sys, &mut ZeroTorque, q0, &[0.0], o, None)
    };
    assert!(matches!(
        run(&[0.0, 1.0], &base),
        Err(Error::InvalidArgument(_))
    ));
    assert!(matches!(
        run(&[f64::NAN], &base),
        Err(Error::NotFinite { .. })
    ));
    assert!(matches!(run(&[0.7], &base), Err(Error::JointLimit { .. })));
    assert!(
        run(
            &[0.7],
            &SimOptions {
                hard_stops: false,
                ..base.clone()
            }
        )
        .is_ok()
    );
    for o in [
        SimOptions {
            t_end: 0.0,
            ..base.clone()
        },
        SimOptions {
            t_end: -1.0,
            ..base.clone()
        },
        SimOptions {
            outputs: Outputs::Count(1),
            ..base.clone()
        },
        SimOptions {
            outputs: Outputs::Times(vec![0.5, 0.2]),
            ..base.clone()
        },
        SimOptions {
            outputs: Outputs::Times(vec![0.5, 2.0]),
            ..base.clone()
        },
        SimOptions {
            integrator: Integrator::Rk4 { dt: 0.0 },
            ..base.clone()
        },
        SimOptions {
            max_steps: 0,
            ..base.clone()
        },
    ] {
        assert!(
            matches!(run(&[0.0], &o), Err(Error::InvalidArgument(_))),
            "{o:?}"
        );
    }
    let mut two = ZeroTorque;
    let _ = &mut two;
    let reference = Quintic {
        a: vec![0.0, 0.0],
        b: vec![1.0, 1.0],
        duration: 1.0,
    };
    let mut ff = FeedForward::new(&reference);
    assert!(ff.dof() == Some(2));
    let e = simulate_system(&mut sys, &mut ff, &[0.0], &[0.0], &base, None).unwrap_err();
    assert!(matches!(e, Error::InvalidArgument(_)), "{e}");
}

#[test]
fn output_times_are_honoured_exactly() {
    let mut sys = pendulum();
    let times = vec![0.0, 0.013, 0.5, 0.5, 0.77, 1.0];
    let o = SimOptions {
        outputs: Outputs::Times(times.clone()),
        ..SimOptions::new(dp(1e-10), 1.0)
    };
    let r = simulate_system(&mut sys, &mut ZeroTorque, &[0.3], &[0.0], &o, None).unwrap();
    assert_eq!(r.times, times);
    assert_eq!(r.q_at(2), r.q_at(3));
    assert_eq!(r.q_at(0), &[0.3]);
}

// ------------------------------------------------------------------ robots

use crate::support;
use kinodyn::model::dh::DhConvention;
use kinodyn::simulation::{RobotSystem, simulate, simulate_with_progress};

fn oracle_fd() -> Vec<serde_json::Value> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/scara_pinocchio.json"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v["forward_dynamics"].as_array().unwrap().clone()
}

fn vecf(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn passive_random_robots_conserve_energy() {
    let mut worst = 0.0_f64;
    for seed in 0..4 {
        let mut r = support::rng(100 + seed);
        let n = 3 + seed as usize;
        let convention = if seed % 2 == 0 {
            DhConvention::Standard
        } else {
            DhConvention::Modified
        };
        let model = support::random_dh_robot(&mut r, n, convention);
        let q0 = support::random_q(&mut r, &model);
        let qd0: Vec<f64> = (0..n).map(|i| 0.5 * ((i as f64) - 1.0)).collect();
        let o = opts(dp(1e-12), 2.0, 201);
        let res = simulate(&model, &mut ZeroTorque, &q0, &qd0, &o).unwrap();
        let mut sys = RobotSystem::new(&model).unwrap();
        let e = res.energies(&mut sys).unwrap().unwrap();
        // Relative to the energy scale of the motion: |E0| or the largest kinetic energy.
        let kmax = (0..res.len())
            .map(|k| {
                kinodyn::dynamics::kinetic_energy(
                    &model,
                    &mut kinodyn::Data::new(&model),
                    res.q_at(k),
                    res.qd_at(k),
                )
            })
            .fold(0.0, f64::max);
        let scale = e[0].abs().max(kmax);
        let drift = e.iter().map(|v| (v - e[0]).abs()).fold(0.0, f64::max) / scale;
        assert!(
            drift < 1e-8,
            "seed {seed}: relative energy drift {drift:e} ({:?})",
            res.stats
        );
        worst = worst.max(drift);
    }
    eprintln!("passive random robots: worst relative energy drift {worst:e}");
}

#[test]
fn passive_scara_conserves_energy() {
    let model = support::scara();
    let q0 = [0.3, 0.5, -0.8, 0.0];
    let qd0 = [0.4, -1.0, 2.0, 0.0];
    let o = SimOptions {
        hard_stops: false,
        ..opts(dp(1e-12), 2.0, 201)
    };
    let res = simulate(&model, &mut ZeroTorque, &q0, &qd0, &o).unwrap();
    let mut sys = RobotSystem::new(&model).unwrap();
    let e = res.energies(&mut sys).unwrap().unwrap();
    let drift = e.iter().map(|v| (v - e[0]).abs()).fold(0.0, f64::max) / e[0].abs();
    assert!(drift < 1e-8, "relative energy drift {drift:e}");
    eprintln!(
        "passive SCARA: relative energy drift {drift:e}, {:?}",
        res.stats
    );
}

#[test]
fn scara_falls_freely_as_the_oracle_says() {
    let model = support::scara();
    for case in oracle_fd() {
        let tau = vecf(&case["tau"]);
        let mut series = TorqueSeries::new(
            vec![0.0],
            tau.clone(),
            4,
            SeriesInterpolation::ZeroOrderHold,
        )
        .unwrap();
        let samples = case["samples_every_0.1s"].as_array().unwrap().clone();
        let times: Vec<f64> = samples.iter().map(|s| s["t"].as_f64().unwrap()).collect();
        for (integ, tol) in [(Integrator::Rk4 { dt: 1e-4 }, 1e-10), (dp(1e-12), 1e-9)] {
            let o = SimOptions {
                hard_stops: false,
                outputs: Outputs::Times(times.clone()),
                ..SimOptions::new(integ, 1.0)
            };
            let res = simulate(
                &model,
                &mut series,
                &vecf(&case["q0"]),
                &vecf(&case["qd0"]),
                &o,
            )
            .unwrap();
            let mut worst = 0.0_f64;
            for (k, s) in samples.iter().enumerate() {
                for (a, b) in res
                    .q_at(k)
                    .iter()
                    .zip(vecf(&s["q"]))
                    .chain(res.qd_at(k).iter().zip(vecf(&s["qd"])))
                {
                    worst = worst.max((a - b).abs());
                }
                // Joint 4 falls freely whatever the other joints do.
                let t = times[k];
                assert!((res.q_at(k)[3] - 0.5 * 9.81 * t * t).abs() < 1e-10, "t {t}");
            }
            assert!(
                worst < tol,
                "{}: {integ:?}: max deviation from the oracle {worst:e}",
                case["name"]
            );
            eprintln!(
                "oracle {}: {integ:?}: max |dq|, |dqd| = {worst:.2e}, {:?}",
                case["name"], res.stats
            );
        }
    }
}

#[test]
fn scara_quill_stops_at_its_lower_end() {
    // Joint 4 (b4, + down) falls until its limit 0.2 m: stop at sqrt(0.4 / g),
    // then rests there; the other joints stay at 0.
    let model = support::scara();
    let o = opts(dp(1e-10), 1.0, 101);
    let res = simulate(&model, &mut ZeroTorque, &[0.0; 4], &[0.0; 4], &o).unwrap();
    assert_eq!(res.events.len(), 1, "{:?}", res.events);
    let ev = res.events[0];
    let t_hit = (0.4_f64 / 9.81).sqrt();
    assert_eq!(
        (ev.joint, ev.side, ev.kind, ev.position),
        (3, LimitSide::Upper, LimitEventKind::Stop, 0.2)
    );
    assert!(
        (ev.time - t_hit).abs() < 1e-9 && (ev.velocity - (0.4_f64 * 9.81).sqrt()).abs() < 1e-8,
        "{ev:?}"
    );
    let last = res.len() - 1;
    assert_eq!(res.q_at(last)[3], 0.2);
    assert_eq!(res.qd_at(last)[3], 0.0);
    assert!(
        res.q_at(last)[..3].iter().all(|v| v.abs() < 1e-12),
        "{:?}",
        res.q_at(last)
    );
    eprintln!(
        "SCARA quill stop at t = {} s (exact {t_hit}), {:?}",
        ev.time, res.stats
    );
    // Ignoring limits is an option; a start outside the limits is an error.
    assert!(
        simulate(
            &model,
            &mut ZeroTorque,
            &[0.0, 0.0, 0.0, 0.3],
            &[0.0; 4],
            &o
        )
        .is_err()
    );
}

fn scara_reference() -> Quintic {
    Quintic {
        a: vec![0.1, 0.0, 0.2, 0.0],
        b: vec![
            0.6,
            std::f64::consts::FRAC_PI_3,
            -std::f64::consts::FRAC_PI_6,
            0.15,
        ],
        duration: 1.0,
    }
}

#[test]
fn feed_forward_reproduces_the_scara_reference() {
    let model = support::scara();
    let reference = scara_reference();
    let mut ff = FeedForward::new(&reference);
    let o = SimOptions {
        integrator: Integrator::dormand_prince(1e-12, 1e-12),
        ..opts(dp(1e-12), 1.2, 1201)
    };
    let res = simulate(&model, &mut ff, &reference.a, &[0.0; 4], &o).unwrap();
    let err = res.tracking_error(&reference).unwrap();
    let max = err.iter().cloned().fold(0.0, f64::max);
    assert!(max < 1e-6, "feed-forward tracking error {err:?}");
    assert!(res.events.is_empty());
    eprintln!(
        "SCARA feed-forward: max joint error {max:.2e} ({err:?}), {:?}",
        res.stats
    );
    // RK4 at 1 ms too.
    let o = opts(Integrator::Rk4 { dt: 1e-3 }, 1.2, 121);
    let res = simulate(&model, &mut ff, &reference.a, &[0.0; 4], &o).unwrap();
    let max4 = res
        .tracking_error(&reference)
        .unwrap()
        .iter()
        .cloned()
        .fold(0.0, f64::max);
    assert!(max4 < 1e-6, "RK4 feed-forward error {max4:e}");
    eprintln!("SCARA feed-forward RK4 dt 1 ms: max joint error {max4:.2e}");
}

#[test]
fn computed_torque_tracks_the_scara_reference_from_a_perturbed_start() {
    let model = support::scara();
    let reference = scara_reference();
    let mut ct = ComputedTorque::critically_damped(&reference, 20.0).unwrap();
    let q0 = [0.15, 0.1, 0.1, 0.05];
    let o = opts(dp(1e-10), 1.5, 151);
    let res = simulate(&model, &mut ct, &q0, &[0.0; 4], &o).unwrap();
    let mut p = TrajectoryPoint::zeros(4);
    let err_at = |k: usize, p: &mut TrajectoryPoint| {
        reference.eval(res.times[k], p);
        (0..4)
            .map(|j| (res.q_at(k)[j] - p.q[j]).abs())
            .fold(0.0, f64::max)
    };
    let e0 = err_at(0, &mut p);
    let e_end = err_at(res.len() - 1, &mut p);
    // e(t) = (e0 + 20 e0 t) exp(-20 t) per joint: ~1e-11 of e0 at 1.5 s.
    assert!(e_end < 1e-8 * e0, "error {e0} -> {e_end}");
    let mut prev = f64::INFINITY;
    for k in (20..res.len()).step_by(10) {
        let e = err_at(k, &mut p);
        assert!(e <= prev + 1e-12, "error grows at t {}", res.times[k]);
        prev = e;
    }
    eprintln!(
        "SCARA computed torque: error {e0:.3} -> {e_end:.2e} at 1.5 s, {:?}",
        res.stats
    );
}

#[test]
fn robot_simulation_reports_progress_and_checks_input() {
    let model = support::scara();
    let mut calls = 0;
    let mut cb = |_f: f64| calls += 1;
    simulate_with_progress(
        &model,
        &mut ZeroTorque,
        &[0.0; 4],
        &[0.0; 4],
        &opts(Integrator::SemiImplicitEuler { dt: 1e-3 }, 0.5, 11),
        Some(&mut cb),
    )
    .unwrap();
    assert!(calls > 10);
    let o = opts(dp(1e-8), 0.5, 11);
    assert!(matches!(
        simulate(&model, &mut ZeroTorque, &[0.0; 3], &[0.0; 4], &o),
        Err(Error::JointCount { .. })
    ));
    assert!(matches!(
        simulate(&model, &mut ZeroTorque, &[0.0; 4], &[f64::NAN; 4], &o),
        Err(Error::NotFinite { .. })
    ));
}

#[test]
fn a_held_joint_is_released_when_the_force_turns() {
    // A unit mass on its lower stop at 0, pushed into it by tau = t - 1 until
    // t = 1; then it leaves: q = (t - 1)^3 / 6.
    let mut sys = Linear {
        m: vec![1.0],
        k: vec![0.0],
        f: vec![0.0],
        limits: vec![Some((0.0, 1.0))],
    };
    let mut s = TorqueSeries::new(
        vec![0.0, 2.0],
        vec![-1.0, 1.0],
        1,
        SeriesInterpolation::Linear,
    )
    .unwrap();
    let r = simulate_system(
        &mut sys,
        &mut s,
        &[0.0],
        &[0.0],
        &opts(dp(1e-11), 2.0, 201),
        None,
    )
    .unwrap();
    assert_eq!(r.events.len(), 1, "{:?}", r.events);
    let ev = r.events[0];
    assert_eq!(
        (ev.kind, ev.side, ev.position),
        (LimitEventKind::Release, LimitSide::Lower, 0.0)
    );
    assert!((ev.time - 1.0).abs() < 1e-12, "release at {}", ev.time);
    for (k, &t) in r.times.iter().enumerate() {
        let exact = if t <= 1.0 {
            0.0
        } else {
            (t - 1.0).powi(3) / 6.0
        };
        assert!(
            (r.q_at(k)[0] - exact).abs() < 1e-10,
            "t {t}: {} vs {exact}",
            r.q_at(k)[0]
        );
    }
}

#[test]
fn passive_robots_with_stops_stay_in_their_limits_and_lose_energy_only_at_stops() {
    let mut stops = 0;
    for seed in 0..6 {
        let mut r = support::rng(200 + seed);
        let mut model = support::random_dh_robot(&mut r, 4, DhConvention::Standard);
        // Give every joint a narrow range around a random start.
        let q0 = support::random_q(&mut r, &model);
        let mut parts = model.parts().clone();
        for (j, joint) in parts.joints.iter_mut().enumerate() {
            joint.limits.position = Some((q0[j] - 0.3, q0[j] + 0.2));
        }
        model = kinodyn::Model::from_parts(parts).unwrap();
        let o = SimOptions {
            max_steps: 100_000,
            ..opts(dp(1e-11), 2.0, 401)
        };
        let res = match simulate(&model, &mut ZeroTorque, &q0, &[0.0; 4], &o) {
            Ok(r) => r,
            Err(e) => panic!("seed {seed}: {e}"),
        };
        let mut sys = RobotSystem::new(&model).unwrap();
        let e = res.energies(&mut sys).unwrap().unwrap();
        let scale = e.iter().map(|v| (v - e[0]).abs()).fold(1e-3, f64::max);
        for k in 0..res.len() {
            for j in 0..4 {
                let (lo, hi) = model.joints()[j].limits.position.unwrap();
                assert!(
                    res.q_at(k)[j] >= lo && res.q_at(k)[j] <= hi,
                    "seed {seed} t {} joint {j}: {} not in [{lo}, {hi}]; events {:?}",
                    res.times[k],
                    res.q_at(k)[j],
                    res.events
                );
            }
            if k > 0 {
                assert!(
                    e[k] <= e[k - 1] + 1e-8 * scale,
                    "seed {seed}: energy rises at t {}: {} -> {}",
                    res.times[k],
                    e[k - 1],
                    e[k]
                );
            }
        }
        for w in res.events.windows(2) {
            assert!(w[0].time <= w[1].time);
        }
        stops += res
            .events
            .iter()
            .filter(|e| e.kind == LimitEventKind::Stop)
            .count();
    }
    assert!(stops > 0, "no stop was hit");
    eprintln!("passive random robots with stops: {stops} stops in 6 runs");
}

#[test]
fn a_diverging_simulation_names_the_joint() {
    // Negative "mass": qdd = -tau... use a spring with huge negative stiffness and RK4.
    let mut sys = Linear {
        m: vec![1.0, 0.0, 0.0, 1.0],
        k: vec![0.0, -1e6],
        f: vec![0.0, 0.0],
        limits: vec![None, None],
    };
    let e = simulate_system(
        &mut sys,
        &mut ZeroTorque,
        &[0.0, 1.0],
        &[0.0, 0.0],
        &opts(Integrator::Rk4 { dt: 0.01 }, 100.0, 11),
        None,
    )
    .unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(e, Error::NonFiniteState { .. }) && msg.contains("(joint "),
        "{msg}"
    );
}

/// The recorded feed-forward torques come from one batched inverse dynamics
/// (`Controller::torques_at`, RNEA's lane kernel): bit for bit the torques
/// of `Controller::torque` per sample, on random robots with drives
/// (rotor inertia, viscous and Coulomb friction), both D-H conventions.
#[test]
fn batched_feed_forward_torques_equal_per_sample_torques() {
    use kinodyn::simulation::{Controller, FeedForward};
    use kinodyn::trajectory::{PolynomialProfile, PolynomialTrajectory};
    use rand::Rng;
    for seed in 0..6 {
        let mut r = support::rng(300 + seed);
        let n = 2 + seed as usize;
        let convention = if seed % 2 == 0 {
            DhConvention::Standard
        } else {
            DhConvention::Modified
        };
        let mut table = support::random_dh_table(&mut r, n, convention);
        for row in &mut table.rows {
            row.drive = kinodyn::Drive {
                rotor_inertia: r.random_range(0.0..1e-4),
                gear_ratio: r.random_range(1.0..100.0),
                viscous: r.random_range(0.0..0.5),
                coulomb: r.random_range(0.0..0.3),
            };
        }
        let model = table
            .to_model(kinodyn::model::dh::DhExtras::default())
            .unwrap();
        let (q0, q1) = (
            support::random_q(&mut r, &model),
            support::random_q(&mut r, &model),
        );
        let reference =
            PolynomialTrajectory::new(PolynomialProfile::Septic4567, &q0, &q1, 1.5).unwrap();
        // 37 samples: not a multiple of the lane count; one before the start
        let times: Vec<f64> = (0..37).map(|k| -0.1 + 1.7 * k as f64 / 36.0).collect();
        let mut sys = RobotSystem::new(&model).unwrap();
        let mut ff = FeedForward::new(&reference);
        let states = vec![0.0; n * times.len()];
        let mut batched = vec![0.0; n * times.len()];
        ff.torques_at(&mut sys, &times, &states, &states, &mut batched)
            .unwrap();
        for (k, &t) in times.iter().enumerate() {
            let mut tau = vec![0.0; n];
            let zero = vec![0.0; n];
            ff.torque(&mut sys, t, &zero, &zero, &mut tau).unwrap();
            assert_eq!(
                &batched[k * n..(k + 1) * n],
                &tau[..],
                "seed {seed}, sample {k}"
            );
        }
    }
}
