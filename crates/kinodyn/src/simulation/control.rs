//! Joint torques as a function of `(t, q, qd)`: recorded torque series, and
//! the classical joint-space control laws (Siciliano, Sciavicco, Villani &
//! Oriolo, *Robotics: Modelling, Planning and Control*, secs. 8.5
//! (PD with gravity compensation) and 8.5.2 (inverse dynamics control)).
//!
//! Every controller allocates its buffers at construction; [`Controller::torque`]
//! does not allocate.

use super::system::MechanicalSystem;
use crate::error::{Error, Result};
use crate::trajectory::{JointTrajectory, TrajectoryPoint};

/// A torque law `tau = u(t, q, qd)`.
pub trait Controller {
    /// Number of joints it drives, where fixed (`None`: any).
    fn dof(&self) -> Option<usize> {
        None
    }
    /// Writes the joint torques (forces for prismatic joints) at `(t, q, qd)`
    /// into `tau` (length n). `system` gives inverse dynamics to model-based laws.
    fn torque(
        &mut self,
        system: &mut dyn MechanicalSystem,
        t: f64,
        q: &[f64],
        qd: &[f64],
        tau: &mut [f64],
    ) -> Result<()>;
    /// [`Controller::torque`] at many samples `(times[k], q[k], qd[k])`, the
    /// states one after another (`nq` values each in `q`, n in `qd`) into
    /// `tau` (n each): the
    /// torques a simulation records at its output times. The default calls
    /// `torque` per sample; a controller may batch it, with the same results.
    fn torques_at(
        &mut self,
        system: &mut dyn MechanicalSystem,
        times: &[f64],
        q: &[f64],
        qd: &[f64],
        tau: &mut [f64],
    ) -> Result<()> {
        let n = system.dof().max(1);
        let nq = system.nq().max(1);
        let states = times.iter().zip(q.chunks_exact(nq)).zip(qd.chunks_exact(n));
        for (((&t, q), qd), tau) in states.zip(tau.chunks_exact_mut(n)) {
            self.torque(system, t, q, qd, tau)?;
        }
        Ok(())
    }
}

/// Zero torque: the passive system.
#[derive(Clone, Copy, Debug, Default)]
pub struct ZeroTorque;

impl Controller for ZeroTorque {
    fn torque(
        &mut self,
        _system: &mut dyn MechanicalSystem,
        _t: f64,
        _q: &[f64],
        _qd: &[f64],
        tau: &mut [f64],
    ) -> Result<()> {
        tau.fill(0.0);
        Ok(())
    }
}

/// How a [`TorqueSeries`] fills in between samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SeriesInterpolation {
    /// Straight lines between samples.
    #[default]
    Linear,
    /// Each sample's value until the next sample (zero-order hold).
    ZeroOrderHold,
}

/// Joint torques sampled at times `t_k`, interpolated in between; before the
/// first and after the last sample the end values hold.
#[derive(Clone, Debug)]
pub struct TorqueSeries {
    times: Vec<f64>,
    values: Vec<f64>,
    dof: usize,
    interpolation: SeriesInterpolation,
}

impl TorqueSeries {
    /// From `times` (strictly increasing, finite, at least one) and `values`
    /// flat by sample: `values[k * dof + j]` is joint `j` at `times[k]`.
    pub fn new(
        times: Vec<f64>,
        values: Vec<f64>,
        dof: usize,
        interpolation: SeriesInterpolation,
    ) -> Result<Self> {
        if times.is_empty() || dof == 0 {
            return Err(Error::InvalidArgument(
                "a torque series needs at least one sample and one joint".into(),
            ));
        }
        if values.len() != times.len() * dof {
            return Err(Error::InvalidArgument(format!(
                "a torque series of {} samples for {dof} joints needs {} values, got {}",
                times.len(),
                times.len() * dof,
                values.len()
            )));
        }
        for (k, t) in times.iter().enumerate() {
            if !t.is_finite() || (k > 0 && *t <= times[k - 1]) {
                return Err(Error::InvalidArgument(format!(
                    "torque series time {} ({t} s) must be finite and after the previous one",
                    k + 1
                )));
            }
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(Error::NotFinite {
                what: format!(
                    "torque series value of joint {} at sample {}",
                    i % dof + 1,
                    i / dof + 1
                ),
                value: values[i],
            });
        }
        Ok(TorqueSeries {
            times,
            values,
            dof,
            interpolation,
        })
    }

    /// From a time series read by [`crate::io::trajectory_csv::read_time_series_csv`]:
    /// one value column per joint, in joint order (N for prismatic joints, N m
    /// for revolute ones). The series' times and values are copied; errors as
    /// [`TorqueSeries::new`] (e.g. an empty series).
    ///
    /// ```
    /// use kinodyn::io::trajectory_csv::parse_time_series_csv;
    /// use kinodyn::simulation::{SeriesInterpolation, TorqueSeries};
    /// let ts = parse_time_series_csv("t [s],tau1,tau2\n0,0,1\n1,2,3\n", "x.csv", 2)?;
    /// let s = TorqueSeries::from_time_series(&ts, SeriesInterpolation::Linear)?;
    /// let mut tau = [0.0; 2];
    /// s.eval(0.5, &mut tau);
    /// assert_eq!(tau, [1.0, 2.0]);
    /// # Ok::<(), kinodyn::Error>(())
    /// ```
    pub fn from_time_series(
        series: &crate::io::trajectory_csv::TimeSeries,
        interpolation: SeriesInterpolation,
    ) -> Result<Self> {
        let (rows, dof) = (series.len(), series.columns());
        let mut values = vec![0.0; rows * dof];
        for j in 0..dof {
            for (k, v) in series.column(j).iter().enumerate() {
                values[k * dof + j] = *v;
            }
        }
        TorqueSeries::new(series.times().to_vec(), values, dof, interpolation)
    }

    /// The sample times, s.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Writes the torques at `t` into `tau` (length `dof`).
    pub fn eval(&self, t: f64, tau: &mut [f64]) {
        let n = self.dof;
        let last = self.times.len() - 1;
        // Index of the first sample after t.
        let k = self.times.partition_point(|&tk| tk <= t);
        if k == 0 {
            tau.copy_from_slice(&self.values[..n]);
        } else if k > last {
            tau.copy_from_slice(&self.values[last * n..]);
        } else {
            let a = &self.values[(k - 1) * n..k * n];
            match self.interpolation {
                SeriesInterpolation::ZeroOrderHold => tau.copy_from_slice(a),
                SeriesInterpolation::Linear => {
                    let b = &self.values[k * n..(k + 1) * n];
                    let s = (t - self.times[k - 1]) / (self.times[k] - self.times[k - 1]);
                    for j in 0..n {
                        tau[j] = a[j] + s * (b[j] - a[j]);
                    }
                }
            }
        }
    }
}

impl Controller for TorqueSeries {
    fn dof(&self) -> Option<usize> {
        Some(self.dof)
    }
    fn torque(
        &mut self,
        _system: &mut dyn MechanicalSystem,
        t: f64,
        _q: &[f64],
        _qd: &[f64],
        tau: &mut [f64],
    ) -> Result<()> {
        self.eval(t, tau);
        Ok(())
    }
}

fn check_gains(name: &str, gains: &[f64], n: usize) -> Result<()> {
    if gains.len() != n {
        return Err(Error::InvalidArgument(format!(
            "{name} has {} gains, the trajectory {n} joints",
            gains.len()
        )));
    }
    if let Some(g) = gains.iter().find(|g| !(g.is_finite() && **g >= 0.0)) {
        return Err(Error::InvalidArgument(format!(
            "{name} gains must be finite and >= 0, got {g}"
        )));
    }
    Ok(())
}

/// Open-loop feed-forward of a reference: `tau(t) = ID(q_r(t), qd_r(t), qdd_r(t))`,
/// the torques that reproduce the reference exactly on the true model.
pub struct FeedForward<'a> {
    reference: &'a dyn JointTrajectory,
    point: TrajectoryPoint,
}

impl<'a> FeedForward<'a> {
    /// Feed-forward of `reference`.
    pub fn new(reference: &'a dyn JointTrajectory) -> Self {
        FeedForward {
            point: TrajectoryPoint::zeros(reference.dof()),
            reference,
        }
    }
}

impl Controller for FeedForward<'_> {
    fn dof(&self) -> Option<usize> {
        Some(self.reference.dof())
    }
    fn torque(
        &mut self,
        system: &mut dyn MechanicalSystem,
        t: f64,
        _q: &[f64],
        _qd: &[f64],
        tau: &mut [f64],
    ) -> Result<()> {
        self.reference.eval(t, &mut self.point);
        let p = &self.point;
        system.inverse_dynamics(p.q.as_slice(), p.qd.as_slice(), p.qdd.as_slice(), tau)
    }
    /// The reference at every time, then one batched inverse dynamics
    /// ([`MechanicalSystem::inverse_dynamics_many`]).
    fn torques_at(
        &mut self,
        system: &mut dyn MechanicalSystem,
        times: &[f64],
        _q: &[f64],
        _qd: &[f64],
        tau: &mut [f64],
    ) -> Result<()> {
        // in blocks, so the reference states take little memory
        const BLOCK: usize = 4096;
        let n = self.reference.dof();
        let mut refs = [(); 3].map(|_| vec![0.0; n * BLOCK.min(times.len())]);
        for (block, tau) in times.chunks(BLOCK).zip(tau.chunks_mut(n * BLOCK)) {
            for (k, &t) in block.iter().enumerate() {
                self.reference.eval(t, &mut self.point);
                let p = &self.point;
                for (r, v) in refs.iter_mut().zip([&p.q, &p.qd, &p.qdd]) {
                    r[k * n..(k + 1) * n].copy_from_slice(v.as_slice());
                }
            }
            let len = n * block.len();
            let [q_r, qd_r, qdd_r] = &refs;
            system.inverse_dynamics_many(&q_r[..len], &qd_r[..len], &qdd_r[..len], tau)?;
        }
        Ok(())
    }
}

/// Computed-torque (inverse dynamics) control:
/// `tau = ID(q, qd, qdd_r + Kd (qd_r - qd) + Kp (q_r - q))`, which makes each
/// joint's error obey `e'' + Kd e' + Kp e = 0` on the true model
/// (Siciliano et al. sec. 8.5.2).
pub struct ComputedTorque<'a> {
    reference: &'a dyn JointTrajectory,
    kp: Vec<f64>,
    kd: Vec<f64>,
    point: TrajectoryPoint,
    qdd: Vec<f64>,
}

impl<'a> ComputedTorque<'a> {
    /// Tracking `reference` with diagonal gains `kp` (1/s^2) and `kd` (1/s), one per joint.
    pub fn new(reference: &'a dyn JointTrajectory, kp: &[f64], kd: &[f64]) -> Result<Self> {
        let n = reference.dof();
        check_gains("Kp", kp, n)?;
        check_gains("Kd", kd, n)?;
        Ok(ComputedTorque {
            reference,
            kp: kp.to_vec(),
            kd: kd.to_vec(),
            point: TrajectoryPoint::zeros(n),
            qdd: vec![0.0; n],
        })
    }

    /// Critically damped gains for natural frequency `omega` (rad/s): `Kp = omega^2`, `Kd = 2 omega`.
    pub fn critically_damped(reference: &'a dyn JointTrajectory, omega: f64) -> Result<Self> {
        let n = reference.dof();
        ComputedTorque::new(reference, &vec![omega * omega; n], &vec![2.0 * omega; n])
    }
}

impl Controller for ComputedTorque<'_> {
    fn dof(&self) -> Option<usize> {
        Some(self.reference.dof())
    }
    fn torque(
        &mut self,
        system: &mut dyn MechanicalSystem,
        t: f64,
        q: &[f64],
        qd: &[f64],
        tau: &mut [f64],
    ) -> Result<()> {
        self.reference.eval(t, &mut self.point);
        let p = &self.point;
        for j in 0..self.qdd.len() {
            self.qdd[j] = p.qdd[j] + self.kd[j] * (p.qd[j] - qd[j]) + self.kp[j] * (p.q[j] - q[j]);
        }
        system.inverse_dynamics(q, qd, &self.qdd, tau)
    }
}

/// Joint PD control with optional gravity compensation:
/// `tau = Kp (q_r - q) + Kd (qd_r - qd) [+ g(q)]`, `g(q) = ID(q, 0, 0)`
/// (Siciliano et al. sec. 8.5.1).
pub struct Pd<'a> {
    reference: &'a dyn JointTrajectory,
    kp: Vec<f64>,
    kd: Vec<f64>,
    gravity_compensation: bool,
    point: TrajectoryPoint,
    zeros: Vec<f64>,
}

impl<'a> Pd<'a> {
    /// Tracking `reference` with diagonal gains `kp` (N m/rad or N/m) and `kd`
    /// (N m s/rad or N s/m); adds `g(q)` when `gravity_compensation`.
    pub fn new(
        reference: &'a dyn JointTrajectory,
        kp: &[f64],
        kd: &[f64],
        gravity_compensation: bool,
    ) -> Result<Self> {
        let n = reference.dof();
        check_gains("Kp", kp, n)?;
        check_gains("Kd", kd, n)?;
        Ok(Pd {
            reference,
            kp: kp.to_vec(),
            kd: kd.to_vec(),
            gravity_compensation,
            point: TrajectoryPoint::zeros(n),
            zeros: vec![0.0; n],
        })
    }
}

impl Controller for Pd<'_> {
    fn dof(&self) -> Option<usize> {
        Some(self.reference.dof())
    }
    fn torque(
        &mut self,
        system: &mut dyn MechanicalSystem,
        t: f64,
        q: &[f64],
        qd: &[f64],
        tau: &mut [f64],
    ) -> Result<()> {
        self.reference.eval(t, &mut self.point);
        if self.gravity_compensation {
            system.inverse_dynamics(q, &self.zeros, &self.zeros, tau)?;
        } else {
            tau.fill(0.0);
        }
        let p = &self.point;
        for j in 0..tau.len() {
            tau[j] += self.kp[j] * (p.q[j] - q[j]) + self.kd[j] * (p.qd[j] - qd[j]);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::io::trajectory_csv::parse_time_series_csv;

    #[test]
    fn torque_series_from_a_time_series_keeps_joint_order_and_times() {
        let text = "t [s],tau1 [N],tau2 [N m],tau3 [N]\n0,1,2,3\n0.5,5,6,7\n2,-1,-2,-3\n";
        let ts = parse_time_series_csv(text, "t.csv", 3).unwrap();
        let lin = TorqueSeries::from_time_series(&ts, SeriesInterpolation::Linear).unwrap();
        assert_eq!(Controller::dof(&lin), Some(3));
        assert_eq!(lin.times(), &[0.0, 0.5, 2.0]);
        let mut tau = [0.0; 3];
        lin.eval(0.25, &mut tau);
        assert_eq!(tau, [3.0, 4.0, 5.0]);
        lin.eval(5.0, &mut tau);
        assert_eq!(tau, [-1.0, -2.0, -3.0]);
        let zoh = TorqueSeries::from_time_series(&ts, SeriesInterpolation::ZeroOrderHold).unwrap();
        zoh.eval(1.9, &mut tau);
        assert_eq!(tau, [5.0, 6.0, 7.0]);
        // the time series' own interpolation agrees with the linear series
        let mut v = [0.0; 3];
        for t in [0.0, 0.1, 0.5, 1.3, 2.0] {
            ts.value_at(t, &mut v);
            lin.eval(t, &mut tau);
            for (a, b) in v.iter().zip(&tau) {
                assert!(
                    (a - b).abs() <= 1e-15 * a.abs().max(1.0),
                    "t = {t}: {v:?} vs {tau:?}"
                );
            }
        }
    }
}
