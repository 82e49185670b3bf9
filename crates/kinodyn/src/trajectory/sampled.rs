//! Sampled trajectories: `N` samples of t, q, qd, qdd and jerk in flat
//! per-joint columns, written by [`sample`] / [`sample_into`], read from and
//! written to CSV by [`crate::io::trajectory_csv`], and themselves a
//! [`JointTrajectory`] (interpolated) so a controller can track a file.

use super::{JointTrajectory, TrajectoryPoint};
use crate::error::{Error, Result};

/// `N` samples of an `n`-joint trajectory, column storage: the times in one
/// vector, and for each of q, qd, qdd, jerk one flat vector of `n` columns of
/// `N` values each (joint `i`'s column is `[i N, (i + 1) N)`), so a joint's
/// series is one contiguous slice ([`SampledTrajectory::q`]) ready to plot.
///
/// As a [`JointTrajectory`] it interpolates: cubic Hermite on q using qd at
/// the two neighbouring samples, linear on qd, qdd and jerk; at a sample time
/// it returns that sample exactly. Before the first sample and after the last
/// it holds the end position at rest (zero qd, qdd, jerk).
#[derive(Clone, Debug)]
pub struct SampledTrajectory {
    dof: usize,
    t: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    jerk: Vec<f64>,
    scratch: TrajectoryPoint,
}

impl PartialEq for SampledTrajectory {
    fn eq(&self, o: &Self) -> bool {
        self.dof == o.dof
            && self.t == o.t
            && self.q == o.q
            && self.qd == o.qd
            && self.qdd == o.qdd
            && self.jerk == o.jerk
    }
}

impl SampledTrajectory {
    /// Zeros: `samples` samples of `dof` joints (buffers for [`sample_into`]).
    pub fn zeros(dof: usize, samples: usize) -> Self {
        let m = dof * samples;
        SampledTrajectory {
            dof,
            t: vec![0.0; samples],
            q: vec![0.0; m],
            qd: vec![0.0; m],
            qdd: vec![0.0; m],
            jerk: vec![0.0; m],
            scratch: TrajectoryPoint::zeros(dof),
        }
    }

    /// From columns: `t` (length `N`, finite, strictly increasing, `N >= 2`)
    /// and `q`, `qd`, `qdd`, `jerk` (each `dof * N`, joint-major as in the
    /// type's docs, finite).
    ///
    /// Errors: [`Error::InvalidArgument`] for wrong lengths, fewer than 2
    /// samples or times that do not increase; [`Error::NotFinite`] naming the
    /// sample.
    pub fn from_columns(
        dof: usize,
        t: Vec<f64>,
        q: Vec<f64>,
        qd: Vec<f64>,
        qdd: Vec<f64>,
        jerk: Vec<f64>,
    ) -> Result<Self> {
        let n = t.len();
        if n < 2 {
            return Err(Error::InvalidArgument(format!(
                "a sampled trajectory needs at least 2 samples, got {n}"
            )));
        }
        for (name, c) in [("q", &q), ("qd", &qd), ("qdd", &qdd), ("jerk", &jerk)] {
            if c.len() != dof * n {
                return Err(Error::InvalidArgument(format!(
                    "{name} has {} values; {dof} joints x {n} samples need {}",
                    c.len(),
                    dof * n
                )));
            }
            if let Some(k) = c.iter().position(|v| !v.is_finite()) {
                return Err(Error::NotFinite {
                    what: format!("{name}{} at sample {}", k / n + 1, k % n),
                    value: c[k],
                });
            }
        }
        if let Some(k) = t.iter().position(|v| !v.is_finite()) {
            return Err(Error::NotFinite {
                what: format!("time at sample {k}"),
                value: t[k],
            });
        }
        if let Some(k) = (1..n).find(|&k| t[k] <= t[k - 1]) {
            return Err(Error::InvalidArgument(format!(
                "times must increase: sample {k} at {} s follows {} s",
                t[k],
                t[k - 1]
            )));
        }
        Ok(SampledTrajectory {
            dof,
            t,
            q,
            qd,
            qdd,
            jerk,
            scratch: TrajectoryPoint::zeros(dof),
        })
    }

    /// Number of samples `N`.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// True when there are no samples (never, for a valid trajectory).
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// The sample times, s.
    pub fn times(&self) -> &[f64] {
        &self.t
    }
    /// Joint `i`'s positions (m or rad), one per sample. Panics if `i >= dof`.
    pub fn q(&self, i: usize) -> &[f64] {
        self.column(&self.q, i)
    }
    /// Joint `i`'s velocities.
    pub fn qd(&self, i: usize) -> &[f64] {
        self.column(&self.qd, i)
    }
    /// Joint `i`'s accelerations.
    pub fn qdd(&self, i: usize) -> &[f64] {
        self.column(&self.qdd, i)
    }
    /// Joint `i`'s jerks.
    pub fn jerk(&self, i: usize) -> &[f64] {
        self.column(&self.jerk, i)
    }
    /// The q, qd and qdd of every joint as flat joint-major columns (joint
    /// `i` of sample `k` at `i * len() + k`), e.g. for [`crate::batch`].
    pub fn columns(&self) -> (&[f64], &[f64], &[f64]) {
        (&self.q, &self.qd, &self.qdd)
    }
    fn column<'a>(&self, c: &'a [f64], i: usize) -> &'a [f64] {
        let n = self.t.len();
        &c[i * n..(i + 1) * n]
    }

    /// Sample `k` as a point (written into `out`, sized `dof`). Panics if `k >= len()`.
    pub fn point(&self, k: usize, out: &mut TrajectoryPoint) {
        let n = self.t.len();
        for i in 0..self.dof {
            out.q[i] = self.q[i * n + k];
            out.qd[i] = self.qd[i * n + k];
            out.qdd[i] = self.qdd[i * n + k];
            out.jerk[i] = self.jerk[i * n + k];
        }
    }

    /// Writes `p` as sample `k` at time `t`. Panics if `k >= len()` or `p` is not sized `dof`.
    pub fn set_point(&mut self, k: usize, t: f64, p: &TrajectoryPoint) {
        let n = self.t.len();
        self.t[k] = t;
        for i in 0..self.dof {
            self.q[i * n + k] = p.q[i];
            self.qd[i * n + k] = p.qd[i];
            self.qdd[i * n + k] = p.qdd[i];
            self.jerk[i * n + k] = p.jerk[i];
        }
    }

    /// Replaces the jerk by the central finite differences of qdd over the
    /// samples (one-sided at the ends).
    pub(crate) fn jerk_from_differences(&mut self) {
        let n = self.t.len();
        for i in 0..self.dof {
            let a = &self.qdd[i * n..(i + 1) * n];
            let j = &mut self.jerk[i * n..(i + 1) * n];
            for (k, jk) in j.iter_mut().enumerate() {
                let (ka, kb) = (k.saturating_sub(1), (k + 1).min(n - 1));
                *jk = (a[kb] - a[ka]) / (self.t[kb] - self.t[ka]);
            }
        }
    }

    /// The peak magnitudes of qd, qdd and jerk of each joint over the samples.
    pub fn peaks(&self) -> TrajectoryPeaks {
        let peak = |c: &[f64]| -> Vec<f64> {
            (0..self.dof)
                .map(|i| {
                    self.column(c, i)
                        .iter()
                        .fold(0.0, |m, v| f64::max(m, v.abs()))
                })
                .collect()
        };
        TrajectoryPeaks {
            velocity: peak(&self.qd),
            acceleration: peak(&self.qdd),
            jerk: peak(&self.jerk),
        }
    }
}

/// Peak magnitudes per joint (SI), from [`SampledTrajectory::peaks`].
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectoryPeaks {
    /// `max_k |qd_i(t_k)|`, m/s or rad/s.
    pub velocity: Vec<f64>,
    /// `max_k |qdd_i(t_k)|`, m/s^2 or rad/s^2.
    pub acceleration: Vec<f64>,
    /// `max_k |jerk_i(t_k)|`, m/s^3 or rad/s^3.
    pub jerk: Vec<f64>,
}

impl JointTrajectory for SampledTrajectory {
    fn dof(&self) -> usize {
        self.dof
    }
    fn duration(&self) -> f64 {
        self.t[self.t.len() - 1]
    }
    fn eval(&self, t: f64, out: &mut TrajectoryPoint) {
        let n = self.t.len();
        if !(t >= self.t[0] && t <= self.t[n - 1]) {
            let k = if t > self.t[n - 1] { n - 1 } else { 0 };
            for i in 0..self.dof {
                out.q[i] = self.q[i * n + k];
                out.qd[i] = 0.0;
                out.qdd[i] = 0.0;
                out.jerk[i] = 0.0;
            }
            return;
        }
        // k with t_k <= t < t_{k+1} (the last interval includes its end)
        let k = (self.t.partition_point(|&tk| tk <= t).max(1) - 1).min(n - 2);
        let h = self.t[k + 1] - self.t[k];
        let u = (t - self.t[k]) / h;
        let (u2, u3) = (u * u, u * u * u);
        let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
        let h10 = u3 - 2.0 * u2 + u;
        let h01 = 3.0 * u2 - 2.0 * u3;
        let h11 = u3 - u2;
        for i in 0..self.dof {
            let (a, b) = (i * n + k, i * n + k + 1);
            out.q[i] = if u == 0.0 {
                self.q[a]
            } else {
                h00 * self.q[a] + h10 * h * self.qd[a] + h01 * self.q[b] + h11 * h * self.qd[b]
            };
            out.qd[i] = (1.0 - u) * self.qd[a] + u * self.qd[b];
            out.qdd[i] = (1.0 - u) * self.qdd[a] + u * self.qdd[b];
            out.jerk[i] = (1.0 - u) * self.jerk[a] + u * self.jerk[b];
        }
    }
}

/// `samples` samples of `traj` evenly over `[0, T]`: `t_k = k T / (N - 1)`,
/// so `t_0 = 0` and `t_{N-1} = T` exactly (the report: `T = 1 s`,
/// `N = 100001`, `dt = 1e-5 s`). Allocates the result once.
///
/// Errors: [`Error::InvalidArgument`] when `samples < 2` or the duration is
/// not finite and > 0.
///
/// ```
/// use kinodyn::trajectory::{sample, PolynomialProfile, PolynomialTrajectory};
/// let tr = PolynomialTrajectory::new(PolynomialProfile::Septic4567, &[0.0], &[1.0], 1.0)?;
/// let s = sample(&tr, 101)?;
/// assert_eq!((s.times()[50], s.q(0)[50]), (0.5, 0.5));
/// # Ok::<(), kinodyn::Error>(())
/// ```
pub fn sample(traj: &dyn JointTrajectory, samples: usize) -> Result<SampledTrajectory> {
    check_samples(samples)?;
    super::check_duration(traj.duration())?;
    let mut out = SampledTrajectory::zeros(traj.dof(), samples);
    sample_into(traj, &mut out)?;
    Ok(out)
}

/// Like [`sample`], into the buffers of `out` (its number of samples and
/// joints are kept; nothing is allocated).
///
/// Errors: [`Error::InvalidArgument`] when `out` has fewer than 2 samples or
/// another number of joints than `traj`, or the duration is not > 0.
pub fn sample_into(traj: &dyn JointTrajectory, out: &mut SampledTrajectory) -> Result<()> {
    sample_range_into(traj, out.len(), 0, out)
}

/// Samples `first .. first + out.len()` of the `samples` evenly spaced
/// samples [`sample`] takes of `traj`, into `out` (bit for bit those of
/// [`sample`]; nothing is allocated): a long trajectory sampled a block at
/// a time.
///
/// Errors: [`Error::InvalidArgument`] when `samples < 2`, the block does not
/// fit in `samples`, `out` has another number of joints than `traj`, or the
/// duration is not > 0.
pub fn sample_range_into(
    traj: &dyn JointTrajectory,
    samples: usize,
    first: usize,
    out: &mut SampledTrajectory,
) -> Result<()> {
    check_samples(samples)?;
    if first.checked_add(out.len()).is_none_or(|end| end > samples) {
        return Err(Error::InvalidArgument(format!(
            "samples {first}..{} are not among the {samples} samples",
            first.saturating_add(out.len())
        )));
    }
    if out.dof != traj.dof() {
        return Err(Error::InvalidArgument(format!(
            "the buffer is for {} joints, the trajectory has {}",
            out.dof,
            traj.dof()
        )));
    }
    let tt = traj.duration();
    super::check_duration(tt)?;
    let mut p = std::mem::replace(&mut out.scratch, TrajectoryPoint::zeros(0));
    for k in 0..out.len() {
        let t = even_time(first + k, samples, tt);
        traj.eval(t, &mut p);
        out.set_point(k, t, &p);
    }
    out.scratch = p;
    Ok(())
}

/// Time of sample `k` of `samples >= 2` evenly spaced over `[0, duration]`:
/// `k * duration / (samples - 1)`, the last exactly `duration`.
pub fn even_time(k: usize, samples: usize, duration: f64) -> f64 {
    if k + 1 == samples {
        duration
    } else {
        k as f64 * duration / (samples - 1) as f64
    }
}

fn check_samples(samples: usize) -> Result<()> {
    if samples < 2 {
        return Err(Error::InvalidArgument(format!(
            "a trajectory needs at least 2 samples (its start and end), got {samples}"
        )));
    }
    Ok(())
}
